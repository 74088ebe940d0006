# localize: pure computation on images and maps (site descriptions, survey
# manifests, descriptors, models, geometric matching, geodesy). It never links
# hal or daemon and does no device I/O.
camploc_add_library(localize
    SOURCES src/site.cpp src/survey.cpp
    PUBLIC_DEPS camploc::core
    PRIVATE_DEPS opencv_imgproc)

include(topo.cmake)
include(route.cmake)
include(geodesy.cmake)
include(geometric.cmake)
include(geo_map.cmake)
