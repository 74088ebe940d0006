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
