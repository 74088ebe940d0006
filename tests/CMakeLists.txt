# Layer 1: unit tests (GoogleTest), one executable per module.
include(core.cmake)
include(site.cmake)
include(topological.cmake)
include(geometric.cmake)
include(mapping.cmake)
include(eval.cmake)
include(hal.cmake)

# Each area adds its tests from its own tests/<area>.cmake, included here.
include(fuzz.cmake)
include(sim.cmake)
include(can.cmake)

# Command-line tools, tested through ctest with their expected output.
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.camploc_help COMMAND camploc --help)
    set_tests_properties(cli.camploc_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "config.*site")
    add_test(NAME cli.config_check_example
        COMMAND camploc config check ${PROJECT_SOURCE_DIR}/config/camplocd.yaml)
    set_tests_properties(cli.config_check_example PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "camplocd.yaml: valid \\(loop 10 Hz, log level info")
    add_test(NAME cli.config_check_bad
        COMMAND camploc config check ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-unknown-key.yaml)
    set_tests_properties(cli.config_check_bad PROPERTIES LABELS cli WILL_FAIL TRUE)
    add_test(NAME cli.config_check_bad_message
        COMMAND camploc config check ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-unknown-key.yaml)
    set_tests_properties(cli.config_check_bad_message PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "bad-unknown-key.yaml:5:3: loop.rate: unknown key 'rate'")
    add_test(NAME cli.camplocd_version COMMAND camplocd --version)
    set_tests_properties(cli.camplocd_version PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "^camplocd ${PROJECT_VERSION}")
    add_test(NAME cli.camplocd_check_config
        COMMAND camplocd --check-config -c ${PROJECT_SOURCE_DIR}/config/camplocd.yaml)
    set_tests_properties(cli.camplocd_check_config PROPERTIES LABELS cli)
endif()
include(qemu-bench.cmake)
include(benchmarks.cmake)
include(replay.cmake)
include(daemon.cmake)
include(thread.cmake)
include(package.cmake)
include(badinput.cmake)
include(systemd.cmake)

# In the sanitizer build a sanitizer report fails every test registered
# here, also where the exit status alone would not: a test with a
# PASS_REGULAR_EXPRESSION passes on any exit status once its text is printed,
# and a script may not look at every child's status. (tools/test-all.sh also
# makes every report abort the process, which fails even a WILL_FAIL test;
# the GoogleTest executables fail on the report's exit status.)
if(CAMPLOC_SANITIZE)
    get_property(_registered DIRECTORY PROPERTY TESTS)
    set_tests_properties(${_registered} PROPERTIES FAIL_REGULAR_EXPRESSION
        "ERROR: AddressSanitizer|ERROR: LeakSanitizer|runtime error: |SUMMARY: UndefinedBehaviorSanitizer")
endif()
