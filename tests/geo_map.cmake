# The geometric map sections (geo.<place id>) and building them from a survey.
camploc_add_test(geo_map_test
    SOURCES geo/geo_map_test.cpp
    DEPS camploc::eval opencv_imgproc opencv_imgcodecs)
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.map_build_geometric_help COMMAND camploc map build --help)
    set_tests_properties(cli.map_build_geometric_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--geometric.*--camera.*--geo-max-views")
endif()
if(CAMPLOC_BUILD_TOOLS)
    # camploc eval geo-drive on a two-place camp made by the test itself.
    add_test(NAME cli.geo_drive
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/geo/geo_drive_cli.sh $<TARGET_FILE:camploc>
            ${PROJECT_SOURCE_DIR}/config/sites/sample-camp.scene.yaml
            ${CMAKE_CURRENT_BINARY_DIR}/geo-drive-cli)
    set_tests_properties(cli.geo_drive PROPERTIES LABELS cli TIMEOUT 600
        PASS_REGULAR_EXPRESSION "ok: [0-9]+ frames")
endif()
if(CAMPLOC_BUILD_TOOLS)
    # Stage 2 on the demo's survey-drive map: resected poses within measured bounds.
    add_test(NAME geo.survey_drive_resection
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/geo/geo_drive_resection.sh $<TARGET_FILE:camploc>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/geo-drive-resection)
    set_tests_properties(geo.survey_drive_resection PROPERTIES LABELS cli TIMEOUT 900
        PASS_REGULAR_EXPRESSION "ok: resected poses within the measured bounds")
endif()
