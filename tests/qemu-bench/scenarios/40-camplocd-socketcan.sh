# Scenario 1: camplocd itself on vcan0 (its SocketCAN transport), against
# can-utils, on a small simulated camp rendered on the host
# (40-camplocd-socketcan.prepare, tests/qemu-bench/prepare-camp.sh).
# a) Lock-step replay of the drive twice: once with the candump-log transport
#    (the reference), once publishing on vcan0 while `candump` records. Both
#    logs are decoded (`camploc can decode --json`) and the pose messages
#    (PositionRapid, VesselHeading, SitePosition, SiteHeading,
#    LocalizationStatus) must be equal frame for frame in every signal except
#    the rolling Counter, the CRC and the NMEA SID; the timestamps differ by
#    design (the log transport stamps the recording's clock, candump the
#    guest's wall clock). At least 3 frames must carry a metric pose and a
#    geodetic fix. Whether the raw frames are also byte-identical is printed.
# b) Real time (the recording paced by its timestamps and looped), on vcan0,
#    watched by a live `camploc can decode --interface vcan0`: once the daemon
#    reports a confident mode (tracking or topological-only) on CAN,
#    reset-belief (built from docs/can-protocol.md, CRC computed in bash) is
#    sent with `cansend` and acknowledged as accepted; the next
#    LocalizationStatus says mode localizing (the belief and the mode machine
#    restarted) and the log says so. Then malformed commands: a bad CRC, 2
#    data bytes, a repeated counter, an unknown code; each is acknowledged
#    with its reason, logged as a warning, and counted: the acknowledgement of
#    the final, valid reset-belief carries RejectedTotal 4 (the heartbeat has
#    no command counter; CommandAck's RejectedTotal is the count on CAN).
#    SIGTERM: exit 0, last heartbeat in state stopping.
set -euo pipefail
. "$CAMPLOC_ROOT/tests/qemu-bench/camplocd-lib.sh"
bench_vcan0
camp=$(bench_camp)
w=/tmp/s40
rm -rf "$w" && mkdir -p "$w"
frames=$(($(wc -l <"$camp/drive/index.tsv") - 1))
echo "camp $camp: drive of $frames frames"

# --- a) lock-step: candump-log transport vs vcan0 ---
bench_config "$w/ref.yaml" "$camp/site.map" "$camp/drive" lockstep candump "$w/ref.log"
bench_config "$w/can.yaml" "$camp/site.map" "$camp/drive" lockstep socketcan
t0=$(date +%s)
camplocd -c "$w/ref.yaml" 2>"$w/ref.err" || { cat "$w/ref.err"; echo "FAIL: reference run"; exit 1; }
t1=$(date +%s)
echo "reference lock-step run (candump-log transport): $((t1 - t0)) s"
candump -L -d vcan0 >"$w/vcan.raw" &
dump=$!
sleep 1
camplocd -c "$w/can.yaml" 2>"$w/can.err" || { cat "$w/can.err"; echo "FAIL: vcan0 run"; exit 1; }
echo "vcan0 lock-step run: $(($(date +%s) - t1)) s"
sleep 1
kill "$dump"
wait "$dump" || true
if grep -q DROPCOUNT "$w/vcan.raw"; then
    grep DROPCOUNT "$w/vcan.raw"
    echo "FAIL: candump's socket dropped frames; expected every frame recorded"
    exit 1
fi
grep '^(' "$w/vcan.raw" >"$w/vcan.log" || true
grep -E "stopped after" "$w/ref.err" "$w/can.err" || true
echo "frames: reference $(wc -l <"$w/ref.log"), vcan0 $(wc -l <"$w/vcan.log")"
# One decoder run for both logs (every camploc start costs seconds under TCG):
# the reference's frames carry the interface name log0.
cat "$w/ref.log" "$w/vcan.log" >"$w/both.log"
bench_decode "$w/both.log" >"$w/both.json"
poses='^(PositionRapid|VesselHeading|SitePosition|SiteHeading|LocalizationStatus)$'
for k in log0 vcan0; do
    jq -c --arg re "$poses" --arg i "$k" \
        'select(.interface == $i and .message != null and (.message | test($re)))
         | [.message, (.signals | del(.Counter, .CRC, .Sid))]' "$w/both.json" >"$w/$k.poses"
done
n=$(wc -l <"$w/log0.poses")
metric=$(grep -c '^\["SitePosition",{"XEast":[-0-9]' "$w/log0.poses" || true)
geo=$(grep -c '^\["PositionRapid",{"Latitude":[-0-9]' "$w/log0.poses" || true)
echo "reference: $n pose frames, $metric with a site position, $geo with latitude/longitude"
grep -m 3 '"XEast":[-0-9]' "$w/log0.poses" || true
if ! diff "$w/log0.poses" "$w/vcan0.poses" >"$w/poses.diff"; then
    head -n 20 "$w/poses.diff"
    echo "FAIL: the decoded poses on vcan0 differ from the lock-step reference" \
        "($(grep -c '^[<>]' "$w/poses.diff") differing lines); expected equal frame for frame"
    exit 1
fi
((n > 0)) || { echo "FAIL: no pose frames decoded; expected $frames frames' worth"; exit 1; }
((metric >= 3 && geo >= 3)) || {
    echo "FAIL: $metric frames with a metric pose, $geo with a fix; expected at least 3 each"
    exit 1
}
echo "decoded poses equal frame for frame ($n frames)"
# (no process substitution: the guest's /dev has no /dev/fd)
cut -d' ' -f3 "$w/ref.log" >"$w/ref.frames"
cut -d' ' -f3 "$w/vcan.log" >"$w/vcan.frames"
if diff "$w/ref.frames" "$w/vcan.frames" >"$w/raw.diff"; then
    echo "raw frames (identifier and data) byte-identical: $(wc -l <"$w/ref.log") frames"
else
    echo "raw frames differ in $(grep -c '^<' "$w/raw.diff") lines (not required):"
    head -n 6 "$w/raw.diff"
fi

# --- b) real time on vcan0: reset-belief acted on, malformed commands counted ---
# A live decoder on vcan0 (one process for the whole part) shows what camplocd
# publishes and acknowledges.
bench_config "$w/rt.yaml" "$camp/site.map" "$camp/drive" realtime socketcan
stdbuf -oL camploc can decode --interface vcan0 --json >"$w/rt.json" 2>"$w/live.err" &
live=$!
sleep 1
camplocd -c "$w/rt.yaml" 2>"$w/rt.err" &
daemon=$!
bench_wait_for "$w/rt.err" "running:" 180
grep "running:" "$w/rt.err"
mode=""
for _ in $(seq 120); do
    mode=$(jq -r 'select(.message == "LocalizationStatus") | .signals.Mode' "$w/rt.json" 2>/dev/null | tail -n 1)
    [[ $mode == 2 || $mode == 3 ]] && break
    sleep 0.5
done
[[ $mode == 2 || $mode == 3 ]] || { tail "$w/rt.err"; echo "FAIL: mode '$mode' on CAN; expected tracking (2) or topological-only (3) before the reset"; exit 1; }
echo "mode on CAN before the reset: $mode"
id=$bench_command_id
ack_count() { jq -r 'select(.message == "CommandAck") | .signals.Result' "$w/rt.json" 2>/dev/null | wc -l; }
# send_and_wait FRAME N: cansend, then wait for the N-th acknowledgement.
send_and_wait() {
    cansend vcan0 "$id#$1"
    local i
    for ((i = 0; i < 100; i++)); do
        (($(ack_count) >= $2)) && return 0
        sleep 0.2
    done
    echo "FAIL: no acknowledgement $2 within 20 s of $id#$1"
    exit 1
}
reset0=$(bench_command 0 1)
echo "reset-belief (counter 0, from docs/can-protocol.md): $id#$reset0"
send_and_wait "$reset0" 1
bad=$(bench_command 1 1)
bad=${bad:0:14}$(printf '%02X' $((0x${bad:14:2} ^ 0x5A)))
send_and_wait "$bad" 2                       # bad CRC
send_and_wait "F101" 3                       # 2 data bytes
send_and_wait "$(bench_command 0 1)" 4       # counter 0 again
send_and_wait "$(bench_command 1 9)" 5       # code 9: unknown
send_and_wait "$(bench_command 2 1)" 6       # reset-belief, counter 2
sleep 1
t_term=$(date +%s%N)
kill -TERM "$daemon"
rc=0
wait "$daemon" || rc=$?
echo "SIGTERM: camplocd exited $rc after $((($(date +%s%N) - t_term) / 1000000)) ms"
sleep 1
kill "$live"
wait "$live" || true
((rc == 0)) || { tail "$w/rt.err"; echo "FAIL: exit $rc after SIGTERM; expected 0"; exit 1; }
jq -c 'select(.message == "CommandAck") | .signals' "$w/rt.json"
results=$(jq -r 'select(.message == "CommandAck") | .signals.Result' "$w/rt.json" | tr '\n' ' ')
[[ $results == "0 1 4 2 3 0 " ]] || {
    echo "FAIL: acknowledgement results '$results'; expected '0 1 4 2 3 0 '" \
        "(accepted, bad CRC, wrong length, bad counter, unknown command, accepted)"
    exit 1
}
total=$(jq -r 'select(.message == "CommandAck") | .signals.RejectedTotal' "$w/rt.json" | tail -n 1)
((total == 4)) || { echo "FAIL: RejectedTotal $total in the last acknowledgement; expected 4"; exit 1; }
# What the daemon did: the LocalizationStatus after the first acknowledgement.
after=$(jq -r 'select(.message == "CommandAck" or .message == "LocalizationStatus")
               | .message + " " + (.signals.Mode // .signals.Result | tostring)' "$w/rt.json" |
    awk '/^CommandAck/ { seen++; next } seen == 1 && !printed { print $2; printed = 1 }')
echo "LocalizationStatus mode after the first reset-belief: $after"
[[ $after == 1 ]] || { echo "FAIL: mode $after after reset-belief; expected 1 (localizing: the belief restarted)"; exit 1; }
resets=$(grep -c "reset-belief command: global relocalization" "$w/rt.err" || true)
((resets == 2)) || { echo "FAIL: the daemon logged $resets resets; expected 2"; exit 1; }
warned=$(grep -c "warning can.commands" "$w/rt.err" || true)
grep "can.commands" "$w/rt.err" || true
((warned == 4)) || { echo "FAIL: $warned rejection warnings in the daemon's log; expected 4"; exit 1; }
last=$(jq -r 'select(.message == "Heartbeat") | .signals.DaemonState' "$w/rt.json" | tail -n 1)
((last == 4)) || { echo "FAIL: last heartbeat state $last; expected 4 (stopping)"; exit 1; }
echo "camplocd on vcan0: lock-step output equals the log transport's; commands acted on and counted"
