# The tests mirror the modules: tests/<module>/ holds the tests of one
# module and tests/<module>.cmake, included here, registers them (the
# GoogleTest executables, each linking the module it tests, and the CLI
# tests of the commands built on that module). The cross-cutting layers,
# the Google Benchmark programs (benchmarks/) and the qemu bench
# (qemu-bench/) follow the same pattern. Included rather than added as
# subdirectories, so every test's build folder is this one (build/tests).
include(core.cmake)
include(site.cmake)
include(topological.cmake)
include(geometric.cmake)
include(mapping.cmake)
include(eval.cmake)
include(localizer.cmake)
include(hal.cmake)
include(can.cmake)
include(daemon.cmake)
include(sim.cmake)
include(replay.cmake)
include(import.cmake)

# Command-line tools, tested through ctest with their expected output.
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.camploc_help COMMAND camploc --help)
    set_tests_properties(cli.camploc_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "config.*site")
    add_test(NAME cli.config_check_example
        COMMAND camploc config check ${PROJECT_SOURCE_DIR}/config/camplocd.yaml)
    set_tests_properties(cli.config_check_example PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "camplocd.yaml: valid \\(loop 10 Hz, log level info")
    # A non-zero exit and the message (expect-error.sh checks both).
    add_test(NAME cli.config_check_bad
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/badinput/expect-error.sh "bad-unknown-key.yaml:5:3: loop.rate: unknown key 'rate'"
            $<TARGET_FILE:camploc> config check ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-unknown-key.yaml)
    set_tests_properties(cli.config_check_bad PROPERTIES LABELS cli)
    add_test(NAME cli.config_check_bad_message
        COMMAND camploc config check ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-unknown-key.yaml)
    set_tests_properties(cli.config_check_bad_message PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "bad-unknown-key.yaml:5:3: loop.rate: unknown key 'rate'")
    add_test(NAME cli.camplocd_version COMMAND camplocd --version)
    set_tests_properties(cli.camplocd_version PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "^camplocd ${PROJECT_VERSION}")
    # --check-config opens and validates the map too: a good one passes
    # (exit 0, saying so), a missing one is a map error (exit 3, named). The
    # example configurations name maps that exist only on a rover or after
    # tools/demo.sh; `camploc config check` checks their syntax above.
    add_test(NAME cli.camplocd_check_config
        COMMAND camplocd --check-config -c ${CMAKE_CURRENT_SOURCE_DIR}/data/camplocd-check-good.yaml)
    set_tests_properties(cli.camplocd_check_config PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "map .*hu-grey.map is valid: site .*; camera and CAN not opened")
    add_test(NAME cli.camplocd_check_config_missing_map
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/badinput/expect-error.sh "camplocd: map: .*no-such.map"
            $<TARGET_FILE:camplocd> --check-config
            -c ${CMAKE_CURRENT_SOURCE_DIR}/data/camplocd-missing-map.yaml)
    set_tests_properties(cli.camplocd_check_config_missing_map PROPERTIES LABELS cli)
    add_test(NAME cli.camplocd_check_config_missing_map_exit_code
        COMMAND sh -c "\"$0\" --check-config -c \"$1\" >/dev/null 2>&1; test $? -eq 3"
            $<TARGET_FILE:camplocd> ${CMAKE_CURRENT_SOURCE_DIR}/data/camplocd-missing-map.yaml)
    set_tests_properties(cli.camplocd_check_config_missing_map_exit_code PROPERTIES LABELS cli)
endif()

# Cross-cutting: the parsers under libFuzzer and their regression inputs,
# damaged maps at start-up, the Debian package, the systemd unit.
include(fuzz.cmake)
include(badinput.cmake)
include(diskfull.cmake)
include(package.cmake)
include(systemd.cmake)

# Programs that are not ctest tests: the Google Benchmark programs, and the
# qemu bench's probe (tests/qemu-bench/bench.sh runs the bench).
include(benchmarks.cmake)
include(qemu-bench.cmake)

# The threaded test cases again, for the ThreadSanitizer build.
include(thread.cmake)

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
