# hal (camploc::hal): devices and OS facilities.
# The clock, the journal log sink and the recording format.
camploc_add_test(hal_base_test
    SOURCES hal/clock_test.cpp hal/recording_format_test.cpp hal/journal_log_sink_test.cpp
        hal/recording_writer_test.cpp
    DEPS camploc::hal opencv_imgcodecs)

# Camera layer tests: pixel conversion, configuration, registry and
# every driver. Device tests skip with a reason when the device is absent.
camploc_add_test(camera_test
    SOURCES hal/pixel_convert_test.cpp hal/camera_config_test.cpp
        hal/pattern_source_test.cpp hal/recording_source_test.cpp
        hal/v4l2_source_test.cpp hal/v4l2_reopen_test.cpp hal/libcamera_source_test.cpp
    DEPS camploc::hal opencv_imgcodecs opencv_imgproc opencv_videoio)
# The V4L2 and libcamera drivers' seams (v4l2_source.h, libcamera_source.h)
# are internal to hal.
target_include_directories(camera_test PRIVATE ${PROJECT_SOURCE_DIR}/hal/src/camera)
if(CAMPLOC_HAVE_LIBCAMERA)
    # The libcamera driver's reopen handling on fake cameras (no hardware).
    target_sources(camera_test PRIVATE hal/libcamera_reopen_test.cpp)
endif()

# The CAN transports (SocketCAN, candump logs, the in-memory bus).
camploc_add_test(can_transport_test
    SOURCES hal/can_transport_test.cpp
    DEPS camploc::hal)

# The V4L2 output writer's host-side parts; the qemu bench runs the writer
# itself against vivid (tests/qemu-bench/scenarios/20-v4l2-loop.sh).
camploc_add_test(v4l2_output_test
    SOURCES hal/v4l2_output_test.cpp
    DEPS camploc::hal opencv_imgproc)

if(CAMPLOC_BUILD_TOOLS)
    set(_rec ${CMAKE_CURRENT_BINARY_DIR}/cli-record-pattern)
    add_test(NAME cli.record_pattern_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${_rec})
    set_tests_properties(cli.record_pattern_clean PROPERTIES LABELS cli
        FIXTURES_SETUP cli_record_pattern)
    add_test(NAME cli.record_pattern
        COMMAND camploc record --driver pattern --frames 5 --rate 10 --width 64 --height 48 --out ${_rec})
    set_tests_properties(cli.record_pattern PROPERTIES LABELS cli
        FIXTURES_REQUIRED cli_record_pattern FIXTURES_SETUP cli_recorded_pattern
        PASS_REGULAR_EXPRESSION "recorded 5 frames in [0-9.]+ s to .*from pattern:bars")
    add_test(NAME cli.record_replay
        COMMAND camploc record --driver recording --input ${_rec} --out ${_rec}-copy --force)
    set_tests_properties(cli.record_replay PROPERTIES LABELS cli
        FIXTURES_REQUIRED cli_recorded_pattern
        PASS_REGULAR_EXPRESSION "recorded 5 frames")
    add_test(NAME cli.record_missing_device
        COMMAND camploc record --driver v4l2 --device /dev/video-camploc-missing --frames 1
            --out ${CMAKE_CURRENT_BINARY_DIR}/cli-record-missing)
    set_tests_properties(cli.record_missing_device PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "camera device '/dev/video-camploc-missing' not found")
    add_test(NAME cli.record_unknown_driver
        COMMAND camploc record --driver nosuch --frames 1
            --out ${CMAKE_CURRENT_BINARY_DIR}/cli-record-unknown)
    set_tests_properties(cli.record_unknown_driver PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "unknown camera driver 'nosuch'; known drivers: v4l2")
    set(_cfgrec ${CMAKE_CURRENT_BINARY_DIR}/cli-record-config)
    add_test(NAME cli.record_config
        COMMAND camploc record --config ${CMAKE_CURRENT_SOURCE_DIR}/hal/data/pattern-camera.yaml
            --frames 3 --out ${_cfgrec} --force)
    set_tests_properties(cli.record_config PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "recorded 3 frames .*from pattern:checker")
    add_test(NAME cli.record_bad_config
        COMMAND camploc record --config ${CMAKE_CURRENT_SOURCE_DIR}/hal/data/bad-camera.yaml
            --frames 1 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-record-bad)
    set_tests_properties(cli.record_bad_config PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "bad-camera.yaml:5:19: camera.v4l2.pixel_format: expected one of auto")
    add_test(NAME cli.cameras COMMAND camploc cameras)
    set_tests_properties(cli.cameras PROPERTIES LABELS cli
        PASS_REGULAR_EXPRESSION "drivers: v4l2")
endif()
