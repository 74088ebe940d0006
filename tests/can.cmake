# CAN transports, protocol, DBC check and geodesy (issue 5).
camploc_add_test(can_geodesy_test
    SOURCES can/geodesy_test.cpp
    DEPS camploc::localize)
camploc_add_test(can_protocol_test
    SOURCES can/can_protocol_test.cpp
    DEPS camploc::daemon)
camploc_add_test(can_transport_test
    SOURCES can/can_transport_test.cpp
    DEPS camploc::hal)

# The DBC cannot drift from the codec: can_dbc_frames writes the codec's
# frames and values, candied (npm, pinned in dbc-check/package-lock.json,
# installed by `npm ci` into the build tree) decodes them with
# config/camploc.dbc, and check.js compares every signal.
add_executable(can_dbc_frames can/dbc_frames.cpp)
target_link_libraries(can_dbc_frames PRIVATE camploc::daemon)
camploc_target_defaults(can_dbc_frames)
find_program(CAMPLOC_NPM npm)
find_program(CAMPLOC_NODE node)
if(CAMPLOC_NPM AND CAMPLOC_NODE)
    set(_dbc_dir ${CMAKE_CURRENT_BINARY_DIR}/dbc-check)
    configure_file(can/dbc-check/package.json ${_dbc_dir}/package.json COPYONLY)
    configure_file(can/dbc-check/package-lock.json ${_dbc_dir}/package-lock.json COPYONLY)
    add_test(NAME can.dbc_npm_ci
        COMMAND ${CAMPLOC_NPM} ci --no-audit --no-fund --loglevel=error
        WORKING_DIRECTORY ${_dbc_dir})
    set_tests_properties(can.dbc_npm_ci PROPERTIES FIXTURES_SETUP can_dbc_npm LABELS dbc
        TIMEOUT 300)
    add_test(NAME can.dbc_write_frames
        COMMAND can_dbc_frames ${_dbc_dir}/frames.json)
    set_tests_properties(can.dbc_write_frames PROPERTIES FIXTURES_SETUP can_dbc_frames
        LABELS dbc)
    add_test(NAME can.dbc_check_candied
        COMMAND ${CAMPLOC_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/can/dbc-check/check.js
            ${PROJECT_SOURCE_DIR}/config/camploc.dbc ${_dbc_dir}/frames.json)
    set_tests_properties(can.dbc_check_candied PROPERTIES
        FIXTURES_REQUIRED "can_dbc_npm;can_dbc_frames" LABELS dbc
        ENVIRONMENT "NODE_PATH=${_dbc_dir}/node_modules"
        PASS_REGULAR_EXPRESSION "signals decoded by candied equal")
else()
    message(STATUS "npm/node not found: the DBC check against candied is not registered")
endif()
