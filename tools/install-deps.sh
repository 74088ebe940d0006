#!/usr/bin/env bash
# Installs everything camploc needs to build, test and run, from Debian 12's
# archive only, and puts the qemu bench's kernel into the bench cache
# (tests/qemu-bench/fetch-kernel.sh), so that no test downloads anything.
# Idempotent: packages already present and a kernel already in the cache are
# left as they are.
#
#   tools/install-deps.sh            build, test and run dependencies
#   tools/install-deps.sh --check    print what is missing, install nothing
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)

packages=(
    # toolchain
    build-essential cmake ninja-build pkg-config git clang-format
    # libraries
    libopencv-dev libeigen3-dev libgeographiclib-dev libcamera-dev
    libsystemd-dev libyaml-cpp-dev libfmt-dev libcli11-dev zlib1g-dev
    # tests and benchmarks
    libgtest-dev libgmock-dev libbenchmark-dev
    # reference tools the tests compare against
    geographiclib-tools can-utils v4l-utils
    # systemd-analyze for the unit file checks
    systemd
    # textures for the camp simulator (real photographs)
    opencv-doc
    # fuzzing: clang with libFuzzer and the sanitizer runtimes
    clang libclang-rt-14-dev
    # the qemu bench (tests/qemu-bench): a real kernel with vcan, vivid and
    # kvaser_pci; the commands bench.sh and its scenarios run (apt, dpkg-deb,
    # flock, timeout, gzip, sha256sum are in Debian's essential set); dbus for
    # the systemd guest; jq reads camploc's JSON output
    qemu-system-x86 busybox-static cpio kmod iproute2 jq dbus
    # the CAN DBC check decodes with the npm package candied (tests/can.cmake)
    nodejs
)
# Debian's nodejs comes without npm (package npm); nodesource's nodejs bundles
# npm and conflicts with that package, so ask for it only when it is missing.
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done

fetch_kernel="$here/../tests/qemu-bench/fetch-kernel.sh"
if [[ "${1:-}" == "--check" ]]; then
    status=0
    if ((${#missing[@]})); then
        echo "missing: ${missing[*]}"
        status=1
    fi
    if ! "$fetch_kernel" --check >/dev/null; then
        echo "missing: the qemu bench's kernel (tests/qemu-bench/fetch-kernel.sh)"
        status=1
    fi
    if ((status == 0)); then
        echo "all dependencies installed"
    fi
    exit "$status"
fi

if ((${#missing[@]} == 0)); then
    echo "install-deps: all ${#packages[@]} packages already installed"
else
    sudo=""
    if [[ $(id -u) -ne 0 ]]; then
        sudo="sudo"
    fi
    echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
    $sudo apt-get update -q
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
# The bench's kernel, into the cache of the user who runs the bench (the
# download needs no root; apt-get update, if needed, runs with sudo).
"$fetch_kernel"
