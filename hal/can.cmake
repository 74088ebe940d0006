# CAN transports: the bus interface, SocketCAN, candump log, in-memory bus,
# and their configuration.
target_sources(camploc_hal PRIVATE
    src/can_bus.cpp src/candump.cpp src/socketcan_bus.cpp src/can_config.cpp)
