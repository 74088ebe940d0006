# Fuzz targets (libFuzzer, clang only): every parser of outside input. Built
# when CAMPLOC_FUZZ is on; each runs as a ctest test with a fixed number of
# executions from its seed corpus in tests/fuzz/corpus/<target>/.
if(CAMPLOC_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        message(FATAL_ERROR "CAMPLOC_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
    endif()
    # Bounded by executions, never by time, so a loaded machine makes a run
    # slower, not shorter or failed. The count of a target whose inputs are
    # costly (map_file) is scaled down by its RUNS_PERCENT so that it stays
    # well under the timeout (map_file took 410 s for 100000 executions on a
    # loaded machine; 25% of that, ~100 s, against a 1800 s timeout).
    set(CAMPLOC_FUZZ_RUNS 100000 CACHE STRING "executions per fuzz target in ctest")
    set(CAMPLOC_FUZZ_TIMEOUT 1800 CACHE STRING "ctest timeout of each fuzz target, seconds")
    add_custom_target(camploc_fuzzers)
    function(camploc_add_fuzzer name)
        cmake_parse_arguments(ARG "" "MAX_LEN;RUNS_PERCENT" "SOURCES;DEPS" ${ARGN})
        if(NOT ARG_MAX_LEN)
            set(ARG_MAX_LEN 4096)
        endif()
        if(NOT ARG_RUNS_PERCENT)
            set(ARG_RUNS_PERCENT 100)
        endif()
        math(EXPR runs "${CAMPLOC_FUZZ_RUNS} * ${ARG_RUNS_PERCENT} / 100")
        add_executable(fuzz_${name} ${ARG_SOURCES})
        target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS})
        camploc_target_defaults(fuzz_${name})
        add_dependencies(camploc_fuzzers fuzz_${name})
        target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
        target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
        set(work ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus/${name})
        add_test(NAME fuzz.${name}
            COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                    ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run-fuzzer.sh $<TARGET_FILE:fuzz_${name}>
                    ${work} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name} ${runs}
                    ${ARG_MAX_LEN})
        set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${CAMPLOC_FUZZ_TIMEOUT})
    endfunction()

    camploc_add_fuzzer(daemon_config SOURCES fuzz/daemon_config_fuzzer.cpp DEPS camploc::daemon)
    camploc_add_fuzzer(site SOURCES fuzz/site_fuzzer.cpp DEPS camploc::site)
    camploc_add_fuzzer(recording_index SOURCES fuzz/recording_index_fuzzer.cpp DEPS camploc::hal)
    # Map seeds are small real map files of a few KB; inputs may grow to 16 KB,
    # and each costs far more than the other targets' (a quarter of the runs).
    camploc_add_fuzzer(map_file SOURCES fuzz/map_file_fuzzer.cpp
        DEPS camploc::topological camploc::geometric ZLIB::ZLIB MAX_LEN 16384 RUNS_PERCENT 25)
    camploc_add_fuzzer(candump SOURCES fuzz/candump_fuzzer.cpp DEPS camploc::hal)
    camploc_add_fuzzer(can_command SOURCES fuzz/can_command_fuzzer.cpp DEPS camploc::can)

    # Writes the generated seeds of map_file, candump and can_command:
    #   build-fuzz/tests/fuzz_make_seeds tests/fuzz/corpus
    add_executable(fuzz_make_seeds fuzz/make_seeds.cpp)
    target_link_libraries(fuzz_make_seeds PRIVATE camploc::can camploc::mapping)
    camploc_target_defaults(fuzz_make_seeds)
endif()

# The inputs the fuzz targets found, as unit tests in every build.
camploc_add_test(fuzz_regression_test
    SOURCES fuzz/fuzz_regression_test.cpp
    DEPS camploc::can camploc::topological)
