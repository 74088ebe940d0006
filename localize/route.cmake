# Return-to-camp guidance: safe routes through the place graph.
target_sources(camploc_localize PRIVATE src/route.cpp)
target_link_libraries(camploc_localize PUBLIC opencv_imgproc)
