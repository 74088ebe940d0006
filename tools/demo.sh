#!/usr/bin/env bash
# The main job on its built-in default. It builds camploc and runs the most
# complete pipeline this version has, and says exactly what it ran.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j "$jobs" --target camplocd camploc

echo "== camplocd --version"
build/daemon/camplocd --version
echo "== camplocd --check-config -c config/camplocd.yaml"
build/daemon/camplocd --check-config -c config/camplocd.yaml
echo
echo "demo: this build validates the daemon configuration only; the camp simulator,"
echo "the localizer and the CAN output are not part of it yet."
