# The unit tests that skip on the build machine because its kernel has no
# CAN and no video drivers, run here against vcan0 and vivid, so they
# execute in CI: the gtest binaries of the build directory under test, with
# a --gtest_filter per device. Fails if a binary is missing, if the filter
# selects no test, or if any selected test fails or is skipped (a skip here
# means the device was not found, which is a bench fault).
#   can_transport_test  KernelCanSocket.*     (vcan0)
#   camera_test         V4l2Source.*Vivid*    (vivid's webcam capture node)
set -euo pipefail
bench_vcan0
bench_vivid
failed=0
run_gtest() {  # run_gtest BINARY FILTER
    local bin="$CAMPLOC_BUILD/tests/$1" out selected ran rc=0
    if [[ ! -x $bin ]]; then
        echo "FAIL: $bin is missing (build the unit tests: cmake --build $CAMPLOC_BUILD)"
        failed=1
        return
    fi
    selected=$("$bin" --gtest_filter="$2" --gtest_list_tests | grep -c '^  ' || true)
    out=$("$bin" --gtest_filter="$2" 2>&1) || rc=$?
    echo "$out"
    ran=$(grep -c '^\[       OK \]' <<<"$out" || true)
    echo "== $1 --gtest_filter=$2: $selected selected, $ran passed, exit $rc"
    if ((selected == 0)); then
        echo "FAIL: $1: the filter $2 selects no test"
        failed=1
    elif grep -q '^\[  SKIPPED \]' <<<"$out"; then
        echo "FAIL: $1: tests skipped in the guest; expected every one to run:"
        grep '^\[  SKIPPED \] [A-Za-z]' <<<"$out" | sort -u
        failed=1
    elif ((rc != 0 || ran != selected)); then
        echo "FAIL: $1: $ran of $selected tests passed (exit $rc)"
        failed=1
    fi
}
run_gtest can_transport_test 'KernelCanSocket.*'
run_gtest camera_test 'V4l2Source.*Vivid*'
((failed == 0))
echo "every device unit test ran in the guest and passed"
