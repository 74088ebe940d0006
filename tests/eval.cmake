# localize/eval (camploc::eval) and the camploc eval commands.
# The grid evaluation helpers (folds, noise, survey grid loader).
camploc_add_test(geo_grid_eval_test
    SOURCES eval/grid_eval_test.cpp
    DEPS camploc::eval)
# On the public datasets (skips when absent); label `dataset` (in every build).
camploc_add_test(geo_dataset_test
    SOURCES eval/strecha_test.cpp
    DEPS camploc::eval
    LABELS dataset)
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.eval_topo_help COMMAND camploc eval topo --help)
    set_tests_properties(cli.eval_topo_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "-border.csv.*NAME\\[:WEIGHT\\]\\+.*--bic.*--lda.*--likelihood-scale.*--transition-variance.*--edge-tolerance")
    add_test(NAME cli.eval_vpr_help COMMAND camploc eval vpr --help)
    set_tests_properties(cli.eval_vpr_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--dataset.*--winter-reference.*--place-size.*--local-contrast.*--pr-png.*--frames-csv")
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
    # A non-zero exit and the message (expect-error.sh checks both).
    add_test(NAME cli.eval_geo_bad_dataset
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/badinput/expect-error.sh "mars not in .*strecha.*kitti"
            $<TARGET_FILE:camploc> eval geo --dataset mars)
    set_tests_properties(cli.eval_geo_bad_dataset PROPERTIES LABELS cli)
endif()
if(CAMPLOC_BUILD_TOOLS)
    # camploc eval geo-drive on a two-place camp made by the test itself.
    add_test(NAME cli.geo_drive
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/eval/geo_drive_cli.sh $<TARGET_FILE:camploc>
            ${PROJECT_SOURCE_DIR}/config/sites/sample-camp.scene.yaml
            ${CMAKE_CURRENT_BINARY_DIR}/geo-drive-cli)
    set_tests_properties(cli.geo_drive PROPERTIES LABELS cli TIMEOUT 600
        PASS_REGULAR_EXPRESSION "ok: [0-9]+ frames")
endif()
if(CAMPLOC_BUILD_TOOLS)
    # Stage 2 on the demo's survey-drive map: resected poses within measured bounds.
    add_test(NAME geo.survey_drive_resection
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/eval/geo_drive_resection.sh $<TARGET_FILE:camploc>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/geo-drive-resection)
    set_tests_properties(geo.survey_drive_resection PROPERTIES LABELS cli TIMEOUT 900
        PASS_REGULAR_EXPRESSION "ok: resected poses within the measured bounds")
endif()
