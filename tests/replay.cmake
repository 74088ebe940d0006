# The replay report (tools/replay): matching and statistics.
if(CAMPLOC_BUILD_TOOLS)
    camploc_add_test(replay_report_test
        SOURCES replay/report_test.cpp
        DEPS camploc::replay)
    add_test(NAME cli.replay_report_help COMMAND camploc replay report --help)
    set_tests_properties(cli.replay_report_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--can.*--recording.*--map")
endif()
