#!/bin/bash
# Runs inside the bench guest (chrooted into the host's read-only root, or
# under systemd on an overlay of it): runs each scenario with a time limit and
# records "PASS|FAIL seconds" in $BENCH_SHARE/results/<scenario>.status.
set -u
share=${BENCH_SHARE:-/run/bench}
. "$share/env"
export CAMPLOC_ROOT CAMPLOC_BUILD BENCH_MODDIR BENCH_KVER BENCH_SCENARIO_TIMEOUT BENCH_SHARE=$share
export HOME=/tmp PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
# modprobe the unpacked kernel's modules (this root's /lib/modules is the host's).
bench_modprobe() { modprobe -d "$BENCH_MODDIR" -S "$BENCH_KVER" "$@"; }
export -f bench_modprobe
# The freshly built binaries: camploc, camplocd and camploc-bench-probe.
export PATH="$CAMPLOC_BUILD/tools:$CAMPLOC_BUILD/daemon:$CAMPLOC_BUILD/tests:$PATH"
# (Re)loads vivid with one capture and one output node, so every scenario
# starts from vivid's defaults whatever the one before did.
bench_vivid() {
    bench_modprobe -r vivid 2>/dev/null || true
    bench_modprobe vivid n_devs=1 node_types=0x101 "$@"
    udevadm settle 2>/dev/null || sleep 0.5
}
# The /dev node of vivid's "vid-cap" or "vid-out" device.
bench_vivid_node() {
    local d
    for d in /sys/class/video4linux/video*; do
        if [[ $(cat "$d/name") == *"-$1" ]]; then
            echo "/dev/$(basename "$d")"
            return 0
        fi
    done
    echo "bench: no vivid $1 node" >&2
    return 1
}
# vcan0 up (created if missing), with can-raw loaded for candump.
bench_vcan0() {
    bench_modprobe can-raw
    bench_modprobe vcan
    ip link show vcan0 >/dev/null 2>&1 || ip link add dev vcan0 type vcan
    ip link set vcan0 up
}
export -f bench_vivid bench_vivid_node bench_vcan0
for s in $BENCH_SCENARIOS; do
    t0=$(date +%s)
    timeout "${BENCH_SCENARIO_TIMEOUT:-480}" bash -c ". '$CAMPLOC_ROOT/tests/qemu-bench/scenarios/$s.sh'" \
        >"$share/results/$s.log" 2>&1
    rc=$?
    t1=$(date +%s)
    if ((rc == 0)); then r=PASS; else r=FAIL; fi
    echo "$r $((t1 - t0))" >"$share/results/$s.status"
done
sync
