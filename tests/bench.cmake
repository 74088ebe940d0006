# The bench: the checker program the qemu guest runs
# (tests/bench/bench.sh builds it with camploc and camplocd), and the unit
# tests of the V4L2 output writer's host-side parts.
add_executable(camploc-bench-probe bench/bench_probe.cpp)
target_link_libraries(camploc-bench-probe PRIVATE camploc::daemon camploc::hal CLI11::CLI11
    opencv_imgproc fmt::fmt)
camploc_target_defaults(camploc-bench-probe)

camploc_add_test(v4l2_output_test
    SOURCES bench/v4l2_output_test.cpp
    DEPS camploc::hal opencv_imgproc)
