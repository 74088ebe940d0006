# camploc eval geo.
target_sources(camploc PRIVATE camploc/geo_commands.cpp camploc/geo_drive_commands.cpp)
target_link_libraries(camploc PRIVATE opencv_imgproc opencv_imgcodecs)
