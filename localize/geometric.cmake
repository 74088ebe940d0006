# Stage 2, geometric localization (issue 7): SIFT clusters, indexed search,
# continuous pose, model serialisation and the evaluation helpers.
target_sources(camploc_localize PRIVATE
    src/geometric.cpp src/geometric_localize.cpp src/geometric_resect.cpp src/geometric_io.cpp
    src/geometric_eval.cpp)
target_link_libraries(camploc_localize PUBLIC opencv_core opencv_features2d
    PRIVATE opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_flann ZLIB::ZLIB)
