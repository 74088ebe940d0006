#!/usr/bin/env bash
# Builds camploc and runs the whole test suite: the normal build (warnings as
# errors) with every ctest test (among them, as root, the Debian package
# installed and removed with dpkg); every test that runs camploc's code again
# under AddressSanitizer + UndefinedBehaviorSanitizer (the unit, CLI and
# integration tests, the guidance drive on the data the normal build rendered;
# left out there: the package, systemd unit and DBC tests, see that step);
# the threading tests (label "thread") under
# ThreadSanitizer; the libFuzzer targets (clang) for a fixed number
# of executions each; and the qemu bench against real kernel drivers.
# Exits non-zero on any failure.
#
#   tools/test-all.sh            both builds
#   JOBS=1 tools/test-all.sh     limit parallelism (default: nproc)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}
start=$(date +%s)

# Free space where the build trees and the tests' temporary files go, in
# GiB: every step prints it, so a "No space left on device" failure says at
# which step the disk ran out.
free_gib() { df -P -BG "$1" | awk 'NR == 2 { sub("G", "", $4); print $4 }'; }
step() {
    printf '\n=== %s (%ds; free: %s GiB here, %s GiB in %s)\n' "$*" "$(($(date +%s) - start))" \
        "$(free_gib .)" "$(free_gib "${TMPDIR:-/tmp}")" "${TMPDIR:-/tmp}"
}

# The four build trees take about 8 GiB (build 2.6, build-asan 3.9,
# build-tsan 0.8, build-fuzz 0.3 GiB on 20 December), the tests a few
# hundred MiB more: warn before spending half an hour on a run that cannot
# finish.
if [ "$(free_gib .)" -lt 10 ]; then
    echo "warning: only $(free_gib .) GiB free here; a full run needs about 10 GiB" >&2
fi

step "configure and build (build/)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCAMPLOC_WERROR=ON >/dev/null
cmake --build build -j "$jobs"

step "ctest: all tests (build/)"
ctest --test-dir build --output-on-failure -j "$jobs"

step "configure and build with ASan+UBSan (build-asan/)"
# The guidance drive test replays the survey, map and drives the normal
# build's ctest rendered (they do not depend on the sanitizer; the Debug+ASan
# renderer would take many times longer), so only its replay runs sanitized.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCAMPLOC_SANITIZE=ON \
    -DCAMPLOC_WERROR=ON -DCAMPLOC_BUILD_BENCHMARKS=OFF \
    -DCAMPLOC_GUIDANCE_DRIVE_DATA="$PWD/build/tests/guidance-drive" >/dev/null
cmake --build build-asan -j "$jobs"

step "ctest: every test of camploc's code under ASan+UBSan (build-asan/)"
# Every ctest test (unit, cli, drive, dataset ...) but three labels, whose
# tests gain nothing from the sanitizers:
#   package  builds the .deb from the build tree and installs it with dpkg;
#            a sanitized build is not what is packaged (and it needs root)
#   systemd  systemd-analyze checks the unit file offline; camplocd is not run
#   dbc      npm ci and node's candied decoder; our program they check
#            (can_dbc_frames) runs sanitized here as cli.can_sample_log
# Every sanitizer report aborts the process (abort_on_error), so it fails the
# test even where a non-zero exit is expected (WILL_FAIL) or only the output
# is matched; tests/CMakeLists.txt also fails such tests on the report text.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:abort_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE '^(package|systemd|dbc)$'

step "configure and build the threading tests with ThreadSanitizer (build-tsan/)"
cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCAMPLOC_TSAN=ON \
    -DCAMPLOC_WERROR=ON -DCAMPLOC_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-tsan -j "$jobs" --target camploc_thread_tests

step "ctest: threading tests under ThreadSanitizer (build-tsan/)"
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp" \
    ctest --test-dir build-tsan --output-on-failure -j "$jobs" -L thread

step "configure and build the fuzz targets with clang + libFuzzer (build-fuzz/)"
CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCAMPLOC_FUZZ=ON -DCAMPLOC_SANITIZE=ON \
    -DCAMPLOC_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-fuzz -j "$jobs" --target camploc_fuzzers

step "ctest: fuzz targets, fixed executions each (build-fuzz/)"
ctest --test-dir build-fuzz --output-on-failure -j "$jobs" -L fuzz

step "bench: real kernel drivers under qemu (tests/qemu-bench/bench.sh)"
tests/qemu-bench/bench.sh --build build

step "all test stages passed"
