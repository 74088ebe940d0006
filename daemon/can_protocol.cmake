# The CAN protocol codec: pure encode/decode functions and the command
# receiver (issue 5). Part of camploc_daemon.
target_sources(camploc_daemon PRIVATE src/can_protocol.cpp src/can_publisher.cpp)
