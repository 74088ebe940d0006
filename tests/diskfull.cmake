# A full disk: every tool exits non-zero with the path and strerror(ENOSPC)
# when its output cannot be written. /dev/full fails every write with ENOSPC
# and needs no root; an image output goes to a symlink full.png -> /dev/full
# (the image writer picks the format by the extension). camplocd's own CAN
# log on a full disk is tested in daemon_pipeline_test (it carries on).
if(CAMPLOC_BUILD_TOOLS)
    set(_expect ${CMAKE_CURRENT_SOURCE_DIR}/badinput/expect-error.sh)
    set(_full_dir ${CMAKE_CURRENT_BINARY_DIR}/diskfull)
    set(_scene ${PROJECT_SOURCE_DIR}/config/sites/sample-camp.scene.yaml)
    set(_enospc "write failed: No space left on device")
    add_test(NAME cli.diskfull_setup
        COMMAND sh -c "mkdir -p \"$0\" && ln -sfn /dev/full \"$0/full.png\"" ${_full_dir})
    set_tests_properties(cli.diskfull_setup PROPERTIES LABELS cli FIXTURES_SETUP cli_diskfull)

    add_test(NAME cli.diskfull_sim_site
        COMMAND ${_expect} "/dev/full: ${_enospc}"
            $<TARGET_FILE:camploc> sim site ${_scene} -o /dev/full)
    add_test(NAME cli.diskfull_sim_render
        COMMAND ${_expect} "full.png: ${_enospc}"
            $<TARGET_FILE:camploc> sim render ${_scene} -o ${_full_dir}/full.png
            --x-m 0 --y-m -80 --yaw-deg 45)
    add_test(NAME cli.diskfull_route_png
        COMMAND ${_expect} "full.png: ${_enospc}"
            $<TARGET_FILE:camploc> route ${_scene} --goal fuel --png ${_full_dir}/full.png)
    add_test(NAME cli.diskfull_can_send_log
        COMMAND ${_expect} "/dev/full: ${_enospc}"
            $<TARGET_FILE:camploc> can send pause --log /dev/full)
    # Printed output: the flush at exit fails.
    add_test(NAME cli.diskfull_stdout
        COMMAND ${_expect} "writing standard output: No space left on device"
            sh -c "\"$0\" route \"$1\" --goal fuel >/dev/full" $<TARGET_FILE:camploc> ${_scene})
    set_tests_properties(cli.diskfull_sim_site cli.diskfull_sim_render cli.diskfull_route_png
        cli.diskfull_can_send_log cli.diskfull_stdout
        PROPERTIES LABELS cli FIXTURES_REQUIRED cli_diskfull)
endif()
