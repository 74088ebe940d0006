# core (camploc::core): the result type, logging, validating YAML access,
# atomic file writes and camera intrinsics.
camploc_add_test(core_test
    SOURCES core/result_test.cpp core/log_test.cpp core/yaml_test.cpp core/files_test.cpp
        core/camera_intrinsics_test.cpp
    DEPS camploc::core)
