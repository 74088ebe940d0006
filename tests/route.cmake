# Tests of return-to-camp route planning and guidance.
camploc_add_test(route_test SOURCES route/route_test.cpp DEPS camploc::localize)
