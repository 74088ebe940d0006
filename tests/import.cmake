# camploc import (tools/camploc/import_commands.cpp): every case of
# tests/import/import_cli.sh is one test, on sequences the script makes.
if(CAMPLOC_BUILD_TOOLS)
    add_test(NAME cli.import_help COMMAND camploc import --help)
    set_tests_properties(cli.import_help PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "kitti \\| tum \\| csv \\| images.*--survey-frames.*--drive-frames.*--place-every-m.*--utm-zone.*--rate-hz")
    foreach(_case tum_good csv_latlon csv_utm missing_kitti_poses missing_image unsorted_tum
            unsorted_csv count_tum count_kitti kitti_layout bad_range no_rate)
        add_test(NAME cli.import_${_case}
            COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/import/import_cli.sh $<TARGET_FILE:camploc>
                ${CMAKE_CURRENT_BINARY_DIR}/import-cli ${_case})
        set_tests_properties(cli.import_${_case} PROPERTIES LABELS cli TIMEOUT 120)
    endforeach()
endif()
# Public recordings through camplocd (tools/real-video.sh): import, map
# build, lock-step replay, replay report. Label `dataset`; they skip when
# ../shared/datasets is absent. Small enough for the sanitizer build: KITTI's
# 25 odd frames and 250 Nordland frames.
if(CAMPLOC_BUILD_TOOLS)
    foreach(_case kitti nordland)
        add_test(NAME real_video.${_case}
            COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/import/real_video_test.sh $<TARGET_FILE:camploc>
                $<TARGET_FILE:camplocd> ${PROJECT_SOURCE_DIR}
                ${CMAKE_CURRENT_BINARY_DIR}/real-video-${_case} ${_case})
        set_tests_properties(real_video.${_case} PROPERTIES LABELS dataset TIMEOUT 1200
            SKIP_RETURN_CODE 77 PASS_REGULAR_EXPRESSION "ok: real video through camplocd")
    endforeach()
endif()
