# Stage 2, geometric localization.
camploc_add_test(geo_test
    SOURCES geo/geometric_test.cpp
    DEPS camploc::eval opencv_imgproc opencv_calib3d opencv_features2d ZLIB::ZLIB)
# On the public datasets (skips when absent); label `dataset` (in every build).
camploc_add_test(geo_dataset_test
    SOURCES geo/strecha_test.cpp
    DEPS camploc::eval
    LABELS dataset)
# Speed (Google Benchmark; never run by ctest).
if(CAMPLOC_BUILD_BENCHMARKS)
    add_executable(geo_benchmark benchmarks/geo_benchmark.cpp)
    target_link_libraries(geo_benchmark PRIVATE camploc::eval opencv_imgproc opencv_flann
        benchmark::benchmark)
    camploc_target_defaults(geo_benchmark)
    # BM_IndexKnn measures stage 2's own search (localize/geometric/src/descriptor_index.h).
    target_include_directories(geo_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/localize/geometric/src)
endif()
# camploc eval geo through ctest.
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.eval_geo_help COMMAND camploc eval geo --help)
    set_tests_properties(cli.eval_geo_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--dataset.*strecha or kitti")
    add_test(NAME cli.eval_geo_missing_datasets
        COMMAND camploc eval geo --dataset strecha --datasets ${CMAKE_CURRENT_BINARY_DIR}/no-datasets)
    set_tests_properties(cli.eval_geo_missing_datasets PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "fountain-P11: dataset folder not found")
    add_test(NAME cli.eval_geo_bad_dataset COMMAND camploc eval geo --dataset mars)
    set_tests_properties(cli.eval_geo_bad_dataset PROPERTIES LABELS cli WILL_FAIL TRUE)
endif()
# The grid evaluation helpers (folds, noise, survey grid loader).
camploc_add_test(geo_grid_eval_test
    SOURCES geo/grid_eval_test.cpp
    DEPS camploc::eval)
# The kd-tree search's distance and result set against OpenCV's (an internal
# header of the localize library, hence its source folder on the path).
camploc_add_test(geo_index_test
    SOURCES geo/descriptor_index_test.cpp
    DEPS camploc::eval opencv_flann)
target_include_directories(geo_index_test PRIVATE ${PROJECT_SOURCE_DIR}/localize/geometric/src)
