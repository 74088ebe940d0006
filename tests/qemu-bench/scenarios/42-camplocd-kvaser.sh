# camplocd on an emulated CAN controller, not vcan: qemu's kvaser_pci
# (SJA1000) twice on one emulated can-bus (bench.sh adds them), Debian's
# kvaser_pci driver, can0 and can1 at 125 kbit/s. camplocd publishes in real
# time on can0 (the camp of prepare-camp.sh, stage 1 only: with stage 2 the
# TCG guest managed under 2 ticks a second); a vehicle-controller stand-in on
# can1 records what arrives (candump) and floods the bus (cangen -g 0).
# What camplocd put on the bus is read from can0's own echo (candump on can0:
# the driver echoes each frame when the controller has sent it): the emulated
# SJA1000 delivers frames to the other controller at once, and its 64-byte
# receive FIFO holds 4 extended 8-byte frames, so of a tick's 8 back-to-back
# frames the last ones overrun can1's FIFO (seen: 1 heartbeat of ~5 reached
# can1; on a real bus a frame takes about 1 ms at 125 kbit/s and the
# receiver keeps up). can1 must still receive camplocd's frames, and its
# overrun count is printed.
# a) The stand-in sends at full rate for 4 s (the bus is saturated: its own
#    sends hit ENOBUFS): camplocd keeps running and its LocalizationStatus
#    and heartbeats still go out (in the flood's 4 s at least 2 heartbeats,
#    1 Hz, and 4 LocalizationStatus: the loop asks for 10 Hz, the loaded TCG
#    guest manages 2-8 ticks a second). The heartbeat follows a tick's pose
#    frames, so it is the one that finds can0's queue full: seen once, 1
#    heartbeat in the flood's 4 s while 32 LocalizationStatus went out,
#    before camplocd sent a dropped heartbeat again on the next tick.
# b) `ip link set can0 down`, 3 s, `up`: camplocd keeps running, logs the
#    link going down and coming back, sends nothing while it is down,
#    publishing resumes (at least 3 LocalizationStatus within 3 s of `up`), without a burst (at most 12 LocalizationStatus in the first
#    second after the first one) and newest first: the first heartbeat after
#    `up` has an uptime of at least the last one before `down` plus the down
#    time minus 1 s (made after `up`, not queued). The CanDiagnostics after
#    `up` count the outage: LinkDownCount 1. No restart: one daemon process
#    throughout, SIGTERM ends it with exit code 0.
# The emulation does not model ACK or bus errors (a frame succeeds with
# nobody else on the bus), so error-passive and bus-off are tested with
# injected error frames instead (ctest DaemonPipeline.CanController*, and
# KernelCanSocket.InjectedErrorFrames* on vcan0 in 05-device-unit-tests).
set -euo pipefail
. "$CAMPLOC_ROOT/tests/qemu-bench/camplocd-lib.sh"
bench_modprobe can-raw
bench_modprobe kvaser_pci
for i in can0 can1; do
    for t in $(seq 20); do ip link show "$i" >/dev/null 2>&1 && break; sleep 0.5; done
    ip link set "$i" up type can bitrate 125000 restart-ms 100
done
ip -details link show can0 | grep -E "can state|sja1000"
camp=$(bench_camp)
w=/tmp/s42
rm -rf "$w" && mkdir -p "$w"
bench_config "$w/rt.yaml" "$camp/site.map" "$camp/drive" realtime socketcan
sed -i -e 's/^  interface: vcan0$/  interface: can0/' -e 's/^localizer: .*/localizer: {stage2: false}/' \
    "$w/rt.yaml"
grep -q "interface: can0" "$w/rt.yaml"

stdbuf -oL candump -D -L can0 >"$w/tx.log" 2>"$w/candump0.err" &
dump0=$!
stdbuf -oL candump -D -L can1 >"$w/rx.log" 2>"$w/candump.err" &
dump=$!
camplocd -c "$w/rt.yaml" 2>"$w/rt.err" &
daemon=$!
bench_wait_for "$w/rt.err" "running:" 180
sleep 3
n=$(wc -l <"$w/rx.log")
((n > 0)) || { tail "$w/rt.err"; echo "FAIL: nothing from camplocd on can0 reached can1"; exit 1; }
echo "can0 -> can1: $n frames before the flood"

# --- a) the stand-in floods the bus from can1 ---
t_flood=$(bench_now)
enobufs=0
end=$(($(date +%s) + 4))
while (($(date +%s) < end)); do
    if ! cangen can1 -g 0 -n 2000 -I 124 -L 8 2>>"$w/cangen.err"; then
        enobufs=$((enobufs + 1))
    fi
done
t_flood_end=$(bench_now)
grep -c "No buffer space available" "$w/cangen.err" | sed 's/^/stand-in: ENOBUFS stops: /' || true
kill -0 "$daemon" 2>/dev/null || { tail "$w/rt.err"; echo "FAIL: camplocd died during the flood"; exit 1; }
sleep 2

# --- b) the daemon's link down and up ---
ip link set can0 down
t_down=$(bench_now)
sleep 3
t_up=$(bench_now)
ip link set can0 up
sleep 5
kill -0 "$daemon" 2>/dev/null || { tail "$w/rt.err"; echo "FAIL: camplocd died while can0 was down"; exit 1; }
t_term=$(bench_now)
kill -TERM "$daemon"
rc=0
wait "$daemon" || rc=$?
((rc == 0)) || { tail "$w/rt.err"; echo "FAIL: exit $rc after SIGTERM; expected 0"; exit 1; }
kill "$dump" "$dump0"
wait "$dump" "$dump0" || true
cp "$w/rt.err" "$BENCH_SHARE/results/42-daemon.log" 2>/dev/null || true
grep -E "CAN can0" "$w/rt.err" || true
ip -details -statistics link show can1 | grep -A1 -E "RX:|re-started"
rx_camploc=$(grep -c ' can1 [0-9A-F]\{8\}#' "$w/rx.log" || true)
tx_camploc=$(grep -c ' can0 [0-9A-F]\{8\}#' "$w/tx.log" || true)
echo "can1 (the stand-in) received $rx_camploc of the $tx_camploc frames camplocd sent on can0"
((rx_camploc > 0)) || { echo "FAIL: can1 received none of camplocd's frames"; exit 1; }
bench_decode "$w/tx.log" >"$w/rx.json"
# The stand-in's own flood frames (id 0x124) are not camploc's: message null.
jq -r --argjson f "$t_flood" --argjson fe "$t_flood_end" --argjson d "$t_down" --argjson u "$t_up" '
    select(.message != null)
    | [(if .t < $f then "before" elif .t < $fe then "flood" elif .t < $d then "between"
        elif .t < $u then "down" else "after" end),
       (.t - $u), .message, (.signals.Counter // -1), (.signals.Uptime // -1),
       (.signals.LinkDownCount // -1), (.t - $f)] | @tsv' "$w/rx.json" >"$w/a.tsv"
awk -F'\t' '{ n[$1 " " $3]++ } END { for (k in n) printf "%s: %d\n", k, n[k] }' "$w/a.tsv" | sort

flood_st=$(awk -F'\t' '$1 == "flood" && $3 == "LocalizationStatus"' "$w/a.tsv" | wc -l)
flood_hb=$(awk -F'\t' '$1 == "flood" && $3 == "Heartbeat"' "$w/a.tsv" | wc -l)
echo "during the flood: camplocd sent $flood_st LocalizationStatus, $flood_hb heartbeats"
((flood_st >= 4 && flood_hb >= 2)) || {
    echo "FAIL: during the 4 s flood camplocd sent $flood_st LocalizationStatus and $flood_hb" \
        "heartbeats; expected at least 4 and 2"
    exit 1
}
indown=$(awk -F'\t' '$1 == "down"' "$w/a.tsv" | wc -l)
((indown == 0)) || { echo "FAIL: camplocd sent $indown frames while can0 was down; expected none"; exit 1; }
resumed=$(awk -F'\t' '$1 == "after" && $2 < 3 && $3 == "LocalizationStatus"' "$w/a.tsv" | wc -l)
((resumed >= 3)) || { echo "FAIL: $resumed LocalizationStatus frames in the 3 s after up; expected at least 3"; exit 1; }
first_s=$(awk -F'\t' '$1 == "after" && $3 == "LocalizationStatus" { if (!t) t = $2 } END { print t }' "$w/a.tsv")
burst=$(awk -F'\t' -v f="$first_s" '$1 == "after" && $3 == "LocalizationStatus" && $2 < f + 1' "$w/a.tsv" | wc -l)
echo "after up: first LocalizationStatus $first_s s after up, $burst in the first second, $resumed in 3 s"
((burst <= 12)) || { echo "FAIL: $burst LocalizationStatus frames in the first second after up; expected at most 12 (10 Hz)"; exit 1; }
up_before=$(awk -F'\t' '$1 != "after" && $1 != "down" && $3 == "Heartbeat" { u = $5 } END { print u }' "$w/a.tsv")
up_after=$(awk -F'\t' '$1 == "after" && $3 == "Heartbeat" { print $5; exit }' "$w/a.tsv")
down_s=$(awk -v u="$t_up" -v d="$t_down" 'BEGIN { printf "%.2f", u - d }')
echo "heartbeat uptime: last before down $up_before s, first after up $up_after s (down ${down_s} s)"
[[ -n $up_before && -n $up_after ]] || { echo "FAIL: expected heartbeats before down and after up"; exit 1; }
awk -v a="$up_after" -v b="$up_before" -v d="$down_s" 'BEGIN { exit !(a >= b + d - 1) }' || {
    echo "FAIL: the first heartbeat after up is from uptime $up_after s; expected at least" \
        "$up_before + $down_s - 1 (a queued stale frame otherwise)"
    exit 1
}
ld_before=$(awk -F'\t' '$1 != "after" && $1 != "down" && $3 == "CanDiagnostics" { c = $6 } END { print c }' "$w/a.tsv")
ld_after=$(awk -F'\t' '$1 == "after" && $3 == "CanDiagnostics" { print $6; exit }' "$w/a.tsv")
echo "CanDiagnostics LinkDownCount: $ld_before before down, $ld_after after up"
[[ $ld_before == 0 && $ld_after == 1 ]] || {
    echo "FAIL: LinkDownCount $ld_before before down and $ld_after after up; expected 0 and 1"
    exit 1
}
grep -q "CAN can0: link down" "$w/rt.err" || { echo "FAIL: the log does not say the link went down"; exit 1; }
grep -q "CAN can0: link up again after" "$w/rt.err" || { echo "FAIL: the log does not say the link came back"; exit 1; }
echo "camplocd on kvaser_pci (SJA1000): kept publishing through a flood of the bus, survived can0 down/up without a stale burst and reported the outage on CanDiagnostics"
