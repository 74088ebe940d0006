# Stage 2, geometric localization (localize/geometric, camploc::geometric).
camploc_add_test(geo_test
    SOURCES geometric/geometric_test.cpp
    DEPS camploc::geometric opencv_imgproc opencv_calib3d opencv_features2d ZLIB::ZLIB)
# The kd-tree search's distance and result set against OpenCV's (an internal
# header of the geometric library, hence its source folder on the path).
camploc_add_test(geo_index_test
    SOURCES geometric/descriptor_index_test.cpp
    DEPS camploc::geometric opencv_flann)
target_include_directories(geo_index_test PRIVATE ${PROJECT_SOURCE_DIR}/localize/geometric/src)
