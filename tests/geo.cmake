# Stage 2, geometric localization (issue 7).
camploc_add_test(geo_test
    SOURCES geo/geometric_test.cpp
    DEPS camploc::localize opencv_imgproc opencv_calib3d opencv_features2d)
# On the public datasets (skips when absent); not in the sanitizer unit pass.
camploc_add_test(geo_dataset_test
    SOURCES geo/strecha_test.cpp
    DEPS camploc::localize
    LABELS dataset)
