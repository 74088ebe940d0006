# Tests of return-to-camp route planning and guidance.
camploc_add_test(route_test SOURCES route/route_test.cpp DEPS camploc::localize)
# Guidance on the sample camp through the GuidancePublisher and its CAN frames (issue 9).
if(CAMPLOC_BUILD_TOOLS)
    camploc_add_test(route_guidance_test
        SOURCES route/guidance_drive_test.cpp
        DEPS camploc::daemon camploc::sim)
endif()
