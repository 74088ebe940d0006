# daemon: wires the camera (hal), the Localizer (localize) and the CAN bus
# (hal, can) together: configuration, the fixed-rate loop, the per-tick
# pipeline and its parts (stage-2 scheduling, commands, health, guidance),
# status and systemd integration. It holds no localization algorithm.
add_subdirectory(can)

configure_file(include/camploc/daemon/version.h.in
    ${CMAKE_CURRENT_BINARY_DIR}/include/camploc/daemon/version.h @ONLY)

camploc_add_library(daemon
    SOURCES
        # configuration
        src/config.cpp
        # the tick: the pipeline and the parts it is made of
        src/pipeline.cpp src/stage2_scheduler.cpp src/command_dispatcher.cpp
        src/health_reporter.cpp src/guidance_publisher.cpp src/can_fault_log.cpp
        # the run loop around it: camera, CAN, signals, systemd
        src/daemon_runner.cpp src/fixed_rate_loop.cpp src/latency.cpp src/mode_machine.cpp
        src/realtime.cpp src/signals.cpp src/systemd_notifier.cpp
    PUBLIC_DEPS camploc::core camploc::localizer camploc::hal camploc::can
    PRIVATE_DEPS PkgConfig::SYSTEMD Threads::Threads)
target_include_directories(camploc_daemon PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)

add_executable(camplocd src/camplocd_main.cpp)
target_link_libraries(camplocd PRIVATE camploc::daemon CLI11::CLI11)
camploc_target_defaults(camplocd)
install(TARGETS camplocd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
