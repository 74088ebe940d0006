# tools: thin command-line front ends over the libraries. Each area adds its
# sources to the camploc executable from its own <area>.cmake file.
add_executable(camploc camploc/main.cpp camploc/config_commands.cpp camploc/outputs.cpp)
target_link_libraries(camploc PRIVATE camploc::daemon camploc::can camploc::eval CLI11::CLI11)
camploc_target_defaults(camploc)
install(TARGETS camploc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
include(topo.cmake)
include(sim.cmake)
include(can.cmake)
include(camera.cmake)
include(geo.cmake)
include(route.cmake)
include(replay.cmake)
include(import.cmake)
