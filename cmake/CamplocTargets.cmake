# Helpers shared by every camploc target. Flags are attached to targets, never
# set globally, so each module states exactly what it builds with.

# ThreadSanitizer cannot be combined with AddressSanitizer, so it is its own
# build (tools/test-all.sh: build-tsan/, the tests labelled "thread").
option(CAMPLOC_TSAN "Build with ThreadSanitizer (not together with CAMPLOC_SANITIZE)" OFF)
if(CAMPLOC_TSAN AND CAMPLOC_SANITIZE)
    message(FATAL_ERROR "CAMPLOC_TSAN and CAMPLOC_SANITIZE exclude each other: ThreadSanitizer "
        "cannot run with AddressSanitizer; configure a separate build directory for each")
endif()
# Every test executable with a test labelled "thread"; the TSan build builds
# only this target.
if(NOT TARGET camploc_thread_tests)
    add_custom_target(camploc_thread_tests)
endif()

# camploc_target_defaults(<target>)
#   C++20, warnings on (errors when CAMPLOC_WERROR is set), and the sanitizer
#   flags of the CAMPLOC_SANITIZE build.
function(camploc_target_defaults target)
    target_compile_features(${target} PUBLIC cxx_std_20)
    set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
        -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
        $<$<BOOL:${CAMPLOC_WERROR}>:-Werror>)
    if(CAMPLOC_SANITIZE)
        target_compile_options(${target} PRIVATE -fsanitize=address,undefined
            -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
        target_link_options(${target} PUBLIC -fsanitize=address,undefined)
    endif()
    if(CAMPLOC_TSAN)
        target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
        target_link_options(${target} PUBLIC -fsanitize=thread)
    endif()
endfunction()

# camploc_add_library(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
#   A module library camploc_<name> with alias camploc::<name>; its public
#   headers live in <dir>/include/camploc/<name>/.
function(camploc_add_library name)
    cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
    add_library(camploc_${name} ${ARG_SOURCES})
    add_library(camploc::${name} ALIAS camploc_${name})
    target_include_directories(camploc_${name} PUBLIC
        $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
    target_link_libraries(camploc_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    set_target_properties(camploc_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    camploc_target_defaults(camploc_${name})
endfunction()

# camploc_add_test(<name> SOURCES ... DEPS ... [LABELS ...] [FIXTURES_REQUIRED ...])
#   A GoogleTest executable registered with ctest test by test; each test
#   requires the given ctest fixtures (made by FIXTURES_SETUP tests).
function(camploc_add_test name)
    cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS;FIXTURES_REQUIRED" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
    camploc_target_defaults(${name})
    target_compile_definitions(${name} PRIVATE
        CAMPLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    if(NOT ARG_LABELS)
        set(ARG_LABELS unit)
    endif()
    set(_properties LABELS "${ARG_LABELS}")
    if(ARG_FIXTURES_REQUIRED)
        list(APPEND _properties FIXTURES_REQUIRED "${ARG_FIXTURES_REQUIRED}")
    endif()
    gtest_discover_tests(${name} PROPERTIES ${_properties}
        DISCOVERY_TIMEOUT 60)
    if("thread" IN_LIST ARG_LABELS)
        add_dependencies(camploc_thread_tests ${name})
    endif()
endfunction()

# camploc_add_thread_test(<name> EXECUTABLE <test executable> FILTER <gtest filter>
#                         COUNT <number of test cases the filter selects>)
#   Registers the test cases of an existing GoogleTest executable that run
#   threads as one ctest test "thread.<name>" labelled "thread", for the
#   ThreadSanitizer build, and adds the executable to camploc_thread_tests.
#   The test passes only when exactly COUNT cases ran and passed and no
#   ThreadSanitizer report was printed (so a renamed test cannot silently
#   leave the filter empty).
function(camploc_add_thread_test name)
    cmake_parse_arguments(ARG "" "EXECUTABLE;FILTER;COUNT" "" ${ARGN})
    add_test(NAME thread.${name} COMMAND ${ARG_EXECUTABLE} --gtest_filter=${ARG_FILTER})
    set_tests_properties(thread.${name} PROPERTIES LABELS thread
        PASS_REGULAR_EXPRESSION "\\[  PASSED  \\] ${ARG_COUNT} tests?\\."
        FAIL_REGULAR_EXPRESSION "ThreadSanitizer|\\[  FAILED  \\]")
    add_dependencies(camploc_thread_tests ${ARG_EXECUTABLE})
endfunction()
