# daemon: wires hal and localize together: configuration, the fixed-rate loop,
# health and status, systemd integration. It holds no algorithm.
add_subdirectory(can)

configure_file(include/camploc/daemon/version.h.in
    ${CMAKE_CURRENT_BINARY_DIR}/include/camploc/daemon/version.h @ONLY)

camploc_add_library(daemon
    SOURCES src/config.cpp
    PUBLIC_DEPS camploc::core camploc::localizer camploc::hal camploc::can)
target_include_directories(camploc_daemon PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
include(runtime.cmake)
include(pipeline.cmake)

add_executable(camplocd src/camplocd_main.cpp)
target_link_libraries(camplocd PRIVATE camploc::daemon CLI11::CLI11)
camploc_target_defaults(camplocd)
install(TARGETS camplocd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
include(guidance.cmake)
