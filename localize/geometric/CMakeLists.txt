# camploc::geometric: stage 2, the position and heading inside a place: SIFT
# reference views of a place, the kd-tree index, cluster verification, the
# relative pose and the resection from posed views, and its map sections.
camploc_add_library(geometric
    SOURCES src/geometric.cpp src/geometric_localize.cpp src/geometric_resect.cpp
            src/geometric_io.cpp src/geo_map.cpp
    PUBLIC_DEPS camploc::site opencv_core opencv_features2d
    PRIVATE_DEPS opencv_imgproc opencv_calib3d opencv_flann)
