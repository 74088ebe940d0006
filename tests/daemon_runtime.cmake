# Tests of the daemon's runtime pieces.
camploc_add_test(daemon_runtime_test
    SOURCES daemon/latency_test.cpp daemon/fixed_rate_loop_test.cpp daemon/mode_machine_test.cpp
            daemon/systemd_notifier_test.cpp daemon/signals_test.cpp daemon/realtime_test.cpp
    DEPS camploc::daemon)

# The systemd unit: verified, and hardened to an exposure of at most 2.0.
find_program(SYSTEMD_ANALYZE systemd-analyze)
if(SYSTEMD_ANALYZE)
    add_test(NAME systemd.unit_verify_and_security
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/systemd/check-unit.sh
                ${PROJECT_SOURCE_DIR}/systemd/camplocd.service $<TARGET_FILE:camplocd> 2.0)
    set_tests_properties(systemd.unit_verify_and_security PROPERTIES LABELS systemd)
else()
    message(WARNING "systemd-analyze not found: the unit file checks will not run")
endif()

# Lock-step stage 2 on worker threads against the inline path, on synthetic
# images (cheap enough for ThreadSanitizer).
camploc_add_test(daemon_pipeline_workers_test
    SOURCES daemon/pipeline_workers_test.cpp daemon/job_threads_test.cpp
    DEPS camploc::daemon camploc::mapping opencv_imgproc)
target_include_directories(daemon_pipeline_workers_test PRIVATE ${PROJECT_SOURCE_DIR}/daemon/src)
