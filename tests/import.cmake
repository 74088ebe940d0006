# camploc import (tools/camploc/import_commands.cpp): every case of
# tests/import/import_cli.sh is one test, on sequences the script makes.
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.import_help COMMAND camploc import --help)
    set_tests_properties(cli.import_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "kitti \\| tum \\| csv \\| images.*--survey-frames.*--drive-frames.*--place-every-m.*--utm-zone.*--rate-hz")
    foreach(_case tum_good csv_latlon csv_utm missing_kitti_poses missing_image unsorted_tum
            unsorted_csv count_tum count_kitti bad_range no_rate)
        add_test(NAME cli.import_${_case}
            COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/import/import_cli.sh $<TARGET_FILE:camploc>
                ${CMAKE_CURRENT_BINARY_DIR}/import-cli ${_case})
        set_tests_properties(cli.import_${_case} PROPERTIES LABELS cli TIMEOUT 120)
    endforeach()
endif()
