# camploc::mapping: offline, survey -> map: the survey manifest, descriptor
# extraction and training of the topological model, and the geometric
# models' reference views. camplocd never links it.
camploc_add_library(mapping
    SOURCES src/survey.cpp src/topo_build.cpp src/geo_build.cpp
    PUBLIC_DEPS camploc::site camploc::topological camploc::geometric
    PRIVATE_DEPS opencv_imgcodecs opencv_imgproc Threads::Threads)
