# Camp simulator tests (tests/sim/) and its speed benchmark.
camploc_add_test(sim_test
    SOURCES sim/sim_scene_test.cpp
    DEPS camploc::sim opencv_imgcodecs)
if(CAMPLOC_BUILD_BENCHMARKS)
    add_executable(sim_benchmark benchmarks/sim_benchmark.cpp)
    target_link_libraries(sim_benchmark PRIVATE camploc::sim benchmark::benchmark)
    camploc_target_defaults(sim_benchmark)
    target_compile_definitions(sim_benchmark PRIVATE CAMPLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
