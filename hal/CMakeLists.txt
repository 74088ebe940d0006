# hal: every device and OS facility: the clock, the journal, recordings,
# camera drivers and CAN transports.
camploc_add_library(hal
    SOURCES src/clock.cpp src/journal_log_sink.cpp src/recording.cpp
    PUBLIC_DEPS camploc::core
    PRIVATE_DEPS opencv_imgcodecs PkgConfig::SYSTEMD)
include(can.cmake)
include(camera.cmake)
include(v4l2_output.cmake)
