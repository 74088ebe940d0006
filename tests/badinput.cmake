# Bad input at start-up: a damaged map given to `camploc map info`
# exits non-zero with a message naming the file and what is wrong, and never
# crashes. The damaged maps are made from a small real map of the fuzz seed
# corpus (tests/fuzz/corpus/map_file/hu-grey.map) at test time.
if(CAMPLOC_BUILD_TOOLS)
    set(_bad ${CMAKE_CURRENT_BINARY_DIR}/bad-maps)
    set(_good ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/map_file/hu-grey.map)
    set(_expect ${CMAKE_CURRENT_SOURCE_DIR}/badinput/expect-error.sh)
    add_test(NAME cli.bad_maps_make
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/badinput/make-bad-maps.sh ${_good} ${_bad})
    set_tests_properties(cli.bad_maps_make PROPERTIES LABELS cli FIXTURES_SETUP cli_bad_maps)
    add_test(NAME cli.map_info_good COMMAND camploc map info ${_good})
    set_tests_properties(cli.map_info_good PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "site fuzz-camp: 4 places; topological model: hu-grey")
    foreach(_case
            "truncated|truncated.map: section 'site': truncated \\(declares [0-9]+ bytes\\)"
            "wrong-version|wrong-version.map: map file version 2 is newer than this build reads \\(1\\); update camploc"
            "old-version|old-version.map: map file version 0, this build reads version 1; rebuild"
            "corrupt|corrupt.map: section 'site': checksum mismatch"
            "empty|empty.map: not a camploc map file \\(only 0 bytes"
            "dir|dir.map: is a directory, not a map file")
        string(FIND "${_case}" "|" _bar)
        string(SUBSTRING "${_case}" 0 ${_bar} _name)
        math(EXPR _bar "${_bar} + 1")
        string(SUBSTRING "${_case}" ${_bar} -1 _regex)
        add_test(NAME cli.map_info_${_name}
            COMMAND ${_expect} "${_regex}" $<TARGET_FILE:camploc> map info ${_bad}/${_name}.map)
        set_tests_properties(cli.map_info_${_name} PROPERTIES LABELS cli
            FIXTURES_REQUIRED cli_bad_maps)
    endforeach()
endif()
