# camploc record / camploc cameras (issue 4, camera layer).
target_sources(camploc PRIVATE camploc/camera_commands.cpp)
target_link_libraries(camploc PRIVATE camploc::hal)
