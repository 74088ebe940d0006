# Return-to-camp guidance on CAN: GuidancePublisher. Part of camploc_daemon.
target_sources(camploc_daemon PRIVATE src/guidance_publisher.cpp)
