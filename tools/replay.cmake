# The replay report (camploc replay report): the computation in the pure
# library camploc::replay (tools/replay/), the decoding and plot in the tool.
camploc_add_library(replay
    SOURCES replay/src/report.cpp replay/src/tum.cpp
    PUBLIC_DEPS camploc::core
    PRIVATE_DEPS fmt::fmt)
target_include_directories(camploc_replay PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/replay/include>)
target_sources(camploc PRIVATE camploc/replay_commands.cpp camploc/replay_can_log.cpp)
target_link_libraries(camploc PRIVATE camploc::replay camploc::hal opencv_imgcodecs opencv_imgproc)
