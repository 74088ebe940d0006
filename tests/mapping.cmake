# localize/mapping (camploc::mapping): the survey manifest and building the
# map from a survey, and the camploc map commands.
camploc_add_test(survey_test
    SOURCES mapping/survey_test.cpp
    DEPS camploc::mapping)
# Building the topological model from a survey, and the stage-1 evaluation
# (camploc::eval: ten-fold, routes, fusion, VPR regressions) on such surveys.
camploc_add_test(map_build_test
    SOURCES mapping/map_build_test.cpp
    DEPS camploc::eval)
# The geometric map sections (geo.<place id>) and building them from a survey.
camploc_add_test(geo_map_test
    SOURCES mapping/geo_map_test.cpp
    DEPS camploc::mapping opencv_imgproc opencv_imgcodecs)
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.map_build_help COMMAND camploc map build --help)
    set_tests_properties(cli.map_build_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--survey.*--site.*--out.*--pca.*--lda")
    add_test(NAME cli.map_info_not_a_map
        COMMAND camploc map info ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-unknown-key.yaml)
    set_tests_properties(cli.map_info_not_a_map PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "bad-unknown-key.yaml: not a camploc map file")
    add_test(NAME cli.map_build_geometric_help COMMAND camploc map build --help)
    set_tests_properties(cli.map_build_geometric_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--geometric.*--camera.*--geo-max-views")
endif()
