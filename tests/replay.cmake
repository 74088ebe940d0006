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
    add_test(NAME cli.replay_report_help COMMAND camploc replay report --help)
    set_tests_properties(cli.replay_report_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "--can.*--recording.*--map.*--tum.*TUM format.*--tum-gt")
endif()
