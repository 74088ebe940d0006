# Return-to-camp guidance on CAN (issue 9): GuidancePublisher. Part of camploc_daemon.
target_sources(camploc_daemon PRIVATE src/guidance_publisher.cpp)
