#!/bin/bash
# Runs inside the bench guest (chrooted into the host's read-only root, or
# under systemd on an overlay of it): runs each scenario with a time limit and
# records "PASS|FAIL seconds" in $BENCH_SHARE/results/<scenario>.status.
set -u
share=${BENCH_SHARE:-/run/bench}
. "$share/env"
export CAMPLOC_ROOT CAMPLOC_BUILD BENCH_MODDIR BENCH_KVER BENCH_SHARE=$share
export HOME=/tmp PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
# modprobe the unpacked kernel's modules (this root's /lib/modules is the host's).
bench_modprobe() { modprobe -d "$BENCH_MODDIR" -S "$BENCH_KVER" "$@"; }
export -f bench_modprobe
for s in $BENCH_SCENARIOS; do
    t0=$(date +%s)
    timeout 300 bash -c ". '$CAMPLOC_ROOT/tests/bench/scenarios/$s.sh'" \
        >"$share/results/$s.log" 2>&1
    rc=$?
    t1=$(date +%s)
    if ((rc == 0)); then r=PASS; else r=FAIL; fi
    echo "$r $((t1 - t0))" >"$share/results/$s.status"
done
sync
