# The replay report (tools/replay): matching and statistics.
if(CAMPLOC_BUILD_TOOLS)
    camploc_add_test(replay_report_test
        SOURCES replay/report_test.cpp replay/tum_test.cpp
        DEPS camploc::replay)
    # The tool's candump reader (tools/camploc/replay_can_log.cpp), compiled
    # in: it is part of the camploc executable, not of a library.
    camploc_add_test(replay_can_log_test
        SOURCES replay/can_log_test.cpp ${PROJECT_SOURCE_DIR}/tools/camploc/replay_can_log.cpp
        DEPS camploc::replay camploc::daemon camploc::hal)
    target_include_directories(replay_can_log_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/camploc)
    # The camp map's place labels (tools/camploc/camp_map_drawing.cpp, part of
    # the camploc executable), on the sample camp.
    camploc_add_test(camp_map_labels_test
        SOURCES replay/camp_map_labels_test.cpp ${PROJECT_SOURCE_DIR}/tools/camploc/camp_map_drawing.cpp
        DEPS camploc::sim camploc::site opencv_imgproc)
    target_include_directories(camp_map_labels_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/camploc)
    target_compile_definitions(camp_map_labels_test PRIVATE
        CAMPLOC_SAMPLE_SCENE="${PROJECT_SOURCE_DIR}/config/sites/sample-camp.scene.yaml")
    add_test(NAME cli.replay_report_help COMMAND camploc replay report --help)
    set_tests_properties(cli.replay_report_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--can.*--recording.*--map.*--png.*--plot-time.*--tum.*TUM format.*--tum-gt.*--window")
    # --plot-time on a simulated drive whose CAN log is written from its
    # ground truth with known errors (no map, no camplocd).
    add_executable(replay_can_log_writer replay/replay_can_log_writer.cpp)
    target_link_libraries(replay_can_log_writer PRIVATE camploc::can camploc::hal fmt::fmt)
    camploc_target_defaults(replay_can_log_writer)
    add_test(NAME cli.replay_report_plot_time
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay/plot_time_cli.sh $<TARGET_FILE:camploc>
            $<TARGET_FILE:replay_can_log_writer>
            ${PROJECT_SOURCE_DIR}/config/sites/sample-camp.scene.yaml
            ${CMAKE_CURRENT_BINARY_DIR}/replay-plot-time)
    set_tests_properties(cli.replay_report_plot_time PROPERTIES LABELS cli TIMEOUT 300
        PASS_REGULAR_EXPRESSION "ok: replay report --plot-time holds")
endif()
