# camploc record / camploc cameras: the camera layer's commands.
target_sources(camploc PRIVATE camploc/camera_commands.cpp)
target_link_libraries(camploc PRIVATE camploc::hal)
