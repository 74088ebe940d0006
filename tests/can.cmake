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
