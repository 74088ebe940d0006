#!/usr/bin/env bash
# The bench: runs camploc's device code against real Linux kernel drivers
# (vcan, vivid, systemd) inside a qemu virtual machine, because the build and
# CI machines' own kernel has no CAN and no video drivers.
#
#   tests/qemu-bench/bench.sh [--build DIR] [--cache DIR] [--keep DIR] [--list] [SCENARIO...]
#
# It takes Debian's own kernel package from the cache (put there by
# tools/install-deps.sh, never installed as this machine's kernel; the bench
# downloads nothing), builds a busybox initramfs, boots the guest with the
# host's root file system shared read-only over virtio-9p (so the freshly
# built binaries and the host's libraries and tools run unchanged), runs
# each scenario in tests/qemu-bench/scenarios/ inside the guest, and prints
# what ran, its result and how long it took. Exits non-zero if any scenario
# fails or the guest does not finish. Facts it relies on are in docs/bench.md.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build="$root/build"
cache="${CAMPLOC_BENCH_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/camploc-bench}"
timeout_s=${CAMPLOC_BENCH_TIMEOUT:-1800}
list=0
keep_dir=""
selected=()
while (($#)); do
    case "$1" in
        --build) build=$(cd "$2" && pwd); shift 2 ;;
        --cache) cache="$2"; shift 2 ;;
        --keep) keep_dir="$2"; shift 2 ;;
        --list) list=1; shift ;;
        -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        -*) echo "bench: unknown option $1 (see --help)" >&2; exit 2 ;;
        *) selected+=("$1"); shift ;;
    esac
done

# A scenario whose header has a line "# bench: known-failing <reason>" is an
# open problem: it runs only when named on the command line, and the default
# run lists it as not run, with its reason, so it is never silently green.
scenarios=()
known_failing=()
for s in "$here"/scenarios/*.sh; do
    name=$(basename "$s" .sh)
    if ((${#selected[@]} == 0)); then
        if reason=$(grep -m1 '^# bench: known-failing' "$s"); then
            known_failing+=("$name: ${reason#\# bench: known-failing }")
            continue
        fi
        scenarios+=("$name")
    elif [[ " ${selected[*]} " == *" $name "* ]]; then
        scenarios+=("$name")
    fi
done
for k in "${known_failing[@]}"; do
    echo "bench: not run (known failing, name it to run it): $k"
done
if ((list)); then
    printf '%s\n' "${scenarios[@]}"
    exit 0
fi
if ((${#scenarios[@]} == 0)); then
    echo "bench: no scenario matches: ${selected[*]}" >&2
    exit 2
fi

log() { printf 'bench: %s\n' "$*"; }
need() {
    command -v "$1" >/dev/null 2>&1 || {
        echo "bench: '$1' is missing; run tools/install-deps.sh" >&2
        exit 2
    }
}
need qemu-system-x86_64
need busybox
need cpio
need depmod
need flock
# The scenarios run the binaries of this build (shared into the guest).
for b in tools/camploc daemon/camplocd tests/camploc-bench-probe; do
    if [[ ! -x "$build/$b" ]]; then
        echo "bench: $build/$b is missing; build it first:" >&2
        echo "  cmake --build $build --target camploc camplocd camploc-bench-probe" >&2
        exit 2
    fi
done

# --- 1. the kernel: Debian's linux-image package, unpacked into the cache by
#        tools/install-deps.sh (tests/qemu-bench/fetch-kernel.sh); nothing is
#        downloaded here ---
# The cache is shared by every bench on this machine (two worktrees, CI and a
# developer), so whatever a run writes into it happens under an exclusive
# flock on "$cache/lock" (fetch-kernel.sh takes the same lock) and appears
# under its final name only when complete (built under a temporary name in
# the cache, then mv, which is atomic within one file system). A run that
# waits for the lock finds the other's result and reuses it. Each run's own
# files live in its run folder (mktemp below).
mkdir -p "$cache"
cleanup=()  # temporary files and folders of this run, removed on exit
trap 'rm -rf "${cleanup[@]}"' EXIT
exec {cache_lock}>"$cache/lock"
lock_cache() {
    if ! flock -n "$cache_lock"; then
        log "waiting for another bench to release the cache lock $cache/lock"
        flock "$cache_lock"
    fi
}
lock_cache
kpkg=$(cat "$cache/kernel-package" 2>/dev/null || true)
kdir="$cache/$kpkg"
if [[ -z $kpkg || ! -f "$kdir/.unpacked" ]]; then
    echo "bench: no kernel in the bench cache $cache; run tools/install-deps.sh" >&2
    echo "  (or tests/qemu-bench/fetch-kernel.sh --cache $cache): the bench downloads nothing" >&2
    exit 2
fi
kver=$(ls "$kdir/lib/modules" | head -n 1)
vmlinuz="$kdir/boot/vmlinuz-$kver"
moddir="$kdir/lib/modules/$kver"
[[ -f "$moddir/modules.dep" ]] || depmod -b "$kdir" "$kver"

# --- 2. the initramfs: busybox and the virtio-9p modules ---
# Named by a checksum of what goes into it (the init script, the busybox
# binary, the module list), so worktrees with different guest-init.sh each
# keep their own instead of rebuilding one file in turn.
initrd_modules="netfs fscache 9pnet 9p virtio_ring virtio 9pnet_virtio virtio_pci_modern_dev
                virtio_pci_legacy_dev virtio_pci overlay"
initrd_key=$({
    cat "$here/guest-init.sh" "$(command -v busybox)"
    echo $initrd_modules
} | sha256sum | cut -c1-16)
initrd="$cache/initramfs-$kver-$initrd_key.cpio.gz"
if [[ ! -f "$initrd" ]]; then
    log "building the initramfs for $kver"
    ird=$(mktemp -d)
    cleanup+=("$ird")
    mkdir -p "$ird"/{bin,dev,proc,sys,host,modules}
    cp "$(command -v busybox)" "$ird/bin/busybox"
    for app in sh mount umount insmod mkdir chroot poweroff cat echo sleep switch_root; do
        ln -s busybox "$ird/bin/$app"
    done
    for m in $initrd_modules; do
        f=$(find "$moddir" -name "$m.ko" -print -quit)
        if [[ -n "$f" ]]; then
            cp "$f" "$ird/modules/"
        fi
    done
    cp "$here/guest-init.sh" "$ird/init"
    chmod +x "$ird/init"
    initrd_tmp=$(mktemp "$initrd.XXXXXX") && chmod 644 "$initrd_tmp"
    cleanup+=("$initrd_tmp")
    (cd "$ird" && find . | cpio -o -H newc --quiet | gzip -1) >"$initrd_tmp"
    mv "$initrd_tmp" "$initrd"
    rm -rf "$ird"
fi
flock -u "$cache_lock"

# --- 3. boot the guest: once chrooted for the plain scenarios, once under
#        systemd for those whose first line is "# bench: systemd" ---
run=$(mktemp -d "$cache/run.XXXXXX")
cleanup+=("$run")
mkdir -p "$run/results"
plain=()
sysd=()
for s in "${scenarios[@]}"; do
    if head -n 1 "$here/scenarios/$s.sh" | grep -q '^# bench: systemd'; then
        sysd+=("$s")
    else
        plain+=("$s")
    fi
done

# Scenarios may have a host-side preparation, scenarios/<name>.prepare (a bash
# script run here before the boot, with the build's tools on PATH), for work
# that is slow under TCG, e.g. rendering a simulated drive. It writes into
# $BENCH_PREP, which the guest sees as $BENCH_SHARE/prep/<name>.
for s in "${scenarios[@]}"; do
    prep="$here/scenarios/$s.prepare"
    [[ -f "$prep" ]] || continue
    mkdir -p "$run/prep/$s"
    log "preparing $s on the host"
    t0=$(date +%s)
    if ! BENCH_PREP="$run/prep/$s" CAMPLOC_ROOT="$root" \
        PATH="$build/tools:$build/daemon:$build/tests:$PATH" bash "$prep" >"$run/prep/$s.log" 2>&1; then
        cat "$run/prep/$s.log" >&2
        echo "bench: preparing $s failed" >&2
        exit 1
    fi
    log "prepared $s in $(($(date +%s) - t0))s"
done

qemu_failed=0
boot() {  # boot MODE SCENARIO...
    local mode=$1
    shift
    {
        echo "CAMPLOC_ROOT='$root'"
        echo "CAMPLOC_BUILD='$build'"
        echo "BENCH_MODDIR='$kdir'"
        echo "BENCH_KVER='$kver'"
        echo "BENCH_SCENARIOS='$*'"
        echo "BENCH_SCENARIO_TIMEOUT='${CAMPLOC_BENCH_SCENARIO_TIMEOUT:-480}'"
    } >"$run/env"
    cp "$here/guest-main.sh" "$run/guest-main.sh"
    local extra="" devices=()
    if [[ $mode == systemd ]]; then
        extra="systemd.unit=bench.target systemd.show_status=0 systemd.log_level=warning"
    else
        # Two emulated SJA1000 controllers (Kvaser PCIcan) on one emulated CAN
        # bus: can0 and can1 once the guest loads kvaser_pci.
        devices=(-object can-bus,id=canbus0 -device kvaser_pci,canbus=canbus0
                 -device kvaser_pci,canbus=canbus0)
    fi
    log "booting kernel $kver ($mode): $*"
    local t0 rc
    t0=$(date +%s)
    set +e
    timeout "$timeout_s" qemu-system-x86_64 -machine q35 -m 1536 -smp 2 -nographic -no-reboot \
        -kernel "$vmlinuz" -initrd "$initrd" "${devices[@]}" \
        -append "console=ttyS0 quiet panic=-1 loglevel=3 bench.mode=$mode $extra" \
        -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap \
        -virtfs local,path="$run",mount_tag=bench,security_model=none,multidevs=remap \
        </dev/null >"$run/console-$mode.log" 2>&1
    rc=$?
    set -e
    cat "$run/guest-main.log" >>"$run/guest-main-$mode.log" 2>/dev/null || true
    log "guest ($mode) ran $(($(date +%s) - t0))s, qemu exit $rc"
    if ((rc == 124)); then
        echo "bench: the $mode guest did not finish within ${timeout_s}s" >&2
        qemu_failed=1
    fi
}
start=$(date +%s)
if ((${#plain[@]})); then boot chroot "${plain[@]}"; fi
if ((${#sysd[@]})); then boot systemd "${sysd[@]}"; fi
elapsed=$(($(date +%s) - start))

# --- 4. results ---
failed=0
printf '\n%-28s %-6s %8s\n' scenario result seconds
for s in "${scenarios[@]}"; do
    st="$run/results/$s.status"
    if [[ -f "$st" ]]; then
        read -r result secs <"$st"
    else
        result=NORUN
        secs=-
    fi
    printf '%-28s %-6s %8s\n' "$s" "$result" "$secs"
    if [[ "$result" != PASS ]]; then
        failed=1
        echo "---- $s log (last 40 lines) ----"
        tail -n 40 "$run/results/$s.log" 2>/dev/null || echo "(no log)"
    fi
done
printf 'bench ran %ds in all\n' "$elapsed"
# --keep DIR: every scenario's log and status, the host-side preparations'
# logs and the guest's logs, passed or failed, for reading afterwards.
if [[ -n $keep_dir ]]; then
    mkdir -p "$keep_dir"
    cp -r "$run/results" "$keep_dir/"
    cp "$run"/guest-main-*.log "$run"/console-*.log "$keep_dir/" 2>/dev/null || true
    for f in "$run"/prep/*.log; do
        [[ -f $f ]] && cp "$f" "$keep_dir/prepare-$(basename "$f")"
    done
    echo "bench: logs kept in $keep_dir"
fi
if ((qemu_failed)); then
    failed=1
fi
if ((failed)); then
    for f in "$run"/guest-main-*.log "$run"/console-*.log; do
        [[ -f $f ]] || continue
        echo "---- $(basename "$f") (last 30 lines) ----"
        tail -n 30 "$f"
    done
    # One folder per failed run (runs may overlap on one machine); the
    # newest is also linked as last-failed-run; the five newest are kept.
    # Under the cache lock, so two failing runs do not prune each other's copy.
    lock_cache
    keep="$cache/failed-run-$(date +%Y%m%dT%H%M%S)-$$"
    cp -r "$run" "$keep"
    ls -dt "$cache"/failed-run-* | tail -n +6 | xargs -r rm -rf
    ln -sfn "$(basename "$keep")" "$cache/last-failed-run"
    flock -u "$cache_lock"
    echo "bench: FAILED (logs kept in $keep)"
    exit 1
fi
echo "bench: all ${#scenarios[@]} scenarios passed"
