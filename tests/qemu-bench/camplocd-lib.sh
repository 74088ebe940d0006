# Shell functions of the camplocd bench scenarios (40-*, 41-*, 55-*; 30-* for the
# command frames), sourced by them in
# the guest: the camp of prepare-camp.sh, configurations, waiting for the
# daemon's log, decoding candump logs into JSON lines.

# The camp rendered on the host by tests/qemu-bench/prepare-camp.sh (the .prepare
# hook of each camplocd scenario).
bench_camp() {
    local d="$BENCH_SHARE/prep/camp"
    if [[ ! -f "$d/complete" ]]; then
        echo "bench: no camp in $d (tests/qemu-bench/prepare-camp.sh did not run)" >&2
        return 1
    fi
    echo "$d"
}

# A camplocd configuration: bench_config FILE MAP DRIVE MODE TRANSPORT [LOG] [EXTRA YAML]
# MODE lockstep | realtime (realtime loops the recording); TRANSPORT candump
# (LOG is its output, interface name log0) | socketcan (vcan0).
bench_config() {
    local file=$1 map=$2 drive=$3 mode=$4 transport=$5 log=${6:-} extra=${7:-}
    local iface=vcan0
    # The candump-log transport only writes the name; "log0" tells its frames
    # apart from vcan0's when both logs are decoded together.
    [[ $transport == candump ]] && iface=log0
    {
        echo "map: $map"
        echo "log: {level: info}"
        echo "camera:"
        echo "  driver: recording"
        if [[ $mode == realtime ]]; then
            echo "  recording: {path: $drive, mode: realtime, loop: true}"
        else
            echo "  recording: {path: $drive, mode: lockstep}"
        fi
        echo "can:"
        echo "  transport: $transport"
        echo "  interface: $iface"
        if [[ $transport == candump ]]; then
            echo "  log: {output: $log}"
        fi
        # 150 query keypoints (default 500): stage 2 stays affordable under TCG.
        echo "localizer: {stage2: true, stage2_max_features: 150}"
        if [[ -n $extra ]]; then
            echo "$extra"
        fi
    } >"$file"
}

# bench_wait_for FILE REGEX SECONDS: until a line of FILE matches.
bench_wait_for() {
    local file=$1 re=$2 limit=$3 i
    for ((i = 0; i < limit * 5; i++)); do
        if grep -Eq -- "$re" "$file" 2>/dev/null; then
            return 0
        fi
        sleep 0.2
    done
    echo "bench: '$re' did not appear in $file within $limit s" >&2
    return 1
}

# JSON lines of a candump log (camploc can decode --json); frames that are
# not camploc's are kept with "message": null.
bench_decode() {
    camploc can decode --json "$1" 2>/dev/null || true
}

# Guest wall-clock time in seconds (candump -L stamps frames with it).
bench_now() {
    date +%s.%N
}

# CRC-8/SAE-J1850 (poly 0x1D, init 0xFF, final xor 0xFF) over the bytes given,
# written from docs/can-protocol.md, independently of the codec.
bench_crc8() {
    local crc=0xFF b i
    for b in "$@"; do
        crc=$((crc ^ b))
        for i in 1 2 3 4 5 6 7 8; do
            if ((crc & 0x80)); then crc=$((((crc << 1) ^ 0x1D) & 0xFF)); else crc=$(((crc << 1) & 0xFF)); fi
        done
    done
    printf '%02X' $((crc ^ 0xFF))
}
# A command frame's 16 hex digits: bench_command COUNTER CODE (argument none).
bench_command() {
    local b0=$((0xF0 | $1)) b1=$2
    printf '%02X%02XFFFFFFFFFF%s' "$b0" "$b1" \
        "$(bench_crc8 0x00 0xEF 0x00 "$b0" "$b1" 0xFF 0xFF 0xFF 0xFF 0xFF)"
}
# shellcheck disable=SC2034  # used by the scenarios that source this file
bench_command_id=0CEF8027  # priority 3, PGN 0xEF00 to camploc (0x80) from 0x27
