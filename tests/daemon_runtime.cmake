# Tests of the daemon's runtime pieces.
camploc_add_test(daemon_runtime_test
    SOURCES daemon/latency_test.cpp daemon/fixed_rate_loop_test.cpp daemon/mode_machine_test.cpp
            daemon/systemd_notifier_test.cpp daemon/signals_test.cpp daemon/realtime_test.cpp
    DEPS camploc::daemon)
