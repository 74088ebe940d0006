#!/usr/bin/env bash
# Builds camploc and runs the whole test suite: the normal build (warnings as
# errors) with every ctest test, then the unit tests again under
# AddressSanitizer + UndefinedBehaviorSanitizer. Exits non-zero on any failure.
#
#   tools/test-all.sh            both builds
#   JOBS=1 tools/test-all.sh     limit parallelism (default: nproc)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}
start=$(date +%s)

step() { printf '\n=== %s (%ds)\n' "$*" "$(($(date +%s) - start))"; }

step "configure and build (build/)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCAMPLOC_WERROR=ON >/dev/null
cmake --build build -j "$jobs"

step "ctest: all tests (build/)"
ctest --test-dir build --output-on-failure -j "$jobs"

step "configure and build with ASan+UBSan (build-asan/)"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCAMPLOC_SANITIZE=ON \
    -DCAMPLOC_WERROR=ON -DCAMPLOC_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-asan -j "$jobs"

step "ctest: unit tests under ASan+UBSan (build-asan/)"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -j "$jobs" -L unit

step "all test stages passed"
