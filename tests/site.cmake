# localize/site (camploc::site): the site description, return-to-camp route
# planning and geodesy.
camploc_add_test(site_test
    SOURCES site/site_test.cpp
    DEPS camploc::site)
camploc_add_test(route_test SOURCES site/route_test.cpp DEPS camploc::site)
camploc_add_test(geodesy_test
    SOURCES site/geodesy_test.cpp
    DEPS camploc::site)
# camploc route on the sample camp, through ctest with its expected output.
if(CAMPLOC_BUILD_TOOLS)
    set(_route_scene ${PROJECT_SOURCE_DIR}/config/sites/sample-camp.scene.yaml)
    add_test(NAME cli.route_sample_fuel
        COMMAND camploc route ${_route_scene} --goal fuel
            --png ${CMAKE_CURRENT_BINARY_DIR}/route-sample-camp.png)
    set_tests_properties(cli.route_sample_fuel PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
        "from route-runway-tents \\(6\\) \\(the far end: longest route to the goal\\) to fuel-station \\(26\\) \\(tag 'fuel'\\): 10 places, cost 360.0 m.*wrote .*route-sample-camp.png")
    add_test(NAME cli.route_cut_off COMMAND camploc route ${_route_scene}
        --goal science-trench --from main-dome)
    set_tests_properties(cli.route_cut_off PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
        "no route in site sample-camp from main-dome \\(13\\) to science-trench \\(22\\): no safe route")
    add_test(NAME cli.route_bad_goal COMMAND camploc route ${_route_scene} --goal bakery)
    set_tests_properties(cli.route_bad_goal PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
        "sample-camp.scene.yaml: --goal 'bakery' is neither a place \\(name or id\\) nor a tag")
    # A non-zero exit and the message (expect-error.sh checks both).
    add_test(NAME cli.route_bad_goal_fails
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/badinput/expect-error.sh "--goal 'bakery' is neither a place"
            $<TARGET_FILE:camploc> route ${_route_scene} --goal bakery)
    set_tests_properties(cli.route_bad_goal_fails PROPERTIES LABELS cli)
endif()
