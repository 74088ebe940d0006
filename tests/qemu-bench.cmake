# The qemu bench: the checker program the qemu guest runs
# (tests/qemu-bench/bench.sh builds it with camploc and camplocd).
add_executable(camploc-bench-probe qemu-bench/bench_probe.cpp)
target_link_libraries(camploc-bench-probe PRIVATE camploc::can camploc::hal CLI11::CLI11
    opencv_imgproc fmt::fmt)
camploc_target_defaults(camploc-bench-probe)
