# CAN transports, protocol, DBC check and geodesy (issue 5).
camploc_add_test(can_geodesy_test
    SOURCES can/geodesy_test.cpp
    DEPS camploc::localize)
