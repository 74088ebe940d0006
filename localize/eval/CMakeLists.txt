# camploc::eval: offline evaluation: the dissertation's ten-fold and grid
# protocols, visual place recognition on public datasets, posed-dataset
# loaders (KITTI, Strecha) and their metrics. camplocd never links it.
camploc_add_library(eval
    SOURCES src/topo_eval.cpp src/geometric_eval.cpp src/geo_drive.cpp
    PUBLIC_DEPS camploc::mapping camploc::localizer
    PRIVATE_DEPS opencv_imgcodecs opencv_imgproc opencv_calib3d)
