# The geometric map sections (geo.<place id>) and building them from a survey.
camploc_add_test(geo_map_test
    SOURCES geo/geo_map_test.cpp
    DEPS camploc::localize opencv_imgproc opencv_imgcodecs)
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.map_build_geometric_help COMMAND camploc map build --help)
    set_tests_properties(cli.map_build_geometric_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--geometric.*--camera.*--geo-max-views")
endif()
