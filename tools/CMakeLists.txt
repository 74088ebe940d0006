# tools: thin command-line front ends over the libraries.
add_executable(camploc camploc/main.cpp)
target_link_libraries(camploc PRIVATE camploc::daemon camploc::localize CLI11::CLI11)
camploc_target_defaults(camploc)
install(TARGETS camploc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
