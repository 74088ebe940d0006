# Scenario 3 (the CAN and daemon faults): camplocd in real time on the camp of
# prepare-camp.sh (the recording paced by its timestamps and looped).
# a) `ip link set vcan0 down`, 3 s, `up` while the daemon publishes on vcan0
#    (candump -D records across it): the daemon keeps running; nothing is
#    received while the link is down; publishing resumes within 3 s of `up`;
#    no burst of stale frames after `up`: at most 12 LocalizationStatus
#    frames in the first second (the loop runs at 10 Hz; the ~30 made while
#    down would show as a burst if they had been queued), the first heartbeat
#    after `up` has an uptime at least the one before `down` plus the time
#    the link was down minus 1 s (it was made after `up`, not queued), the
#    LocalizationStatus or the Heartbeat counter jumps (frames made while down
#    were dropped; both cannot have dropped a multiple of 16),
#    and no pose frame after `up` has an EstimateAge beyond the largest seen
#    before `down` plus 0.5 s.
# b) SIGHUP with a corrupted map file (its section checksums no longer match):
#    the log says the reload failed and the old map stays; the heartbeat's
#    DaemonState turns degraded (3) (docs/can-protocol.md, Heartbeat) while
#    poses go on (LocalizationStatus with a place); the good map back and
#    SIGHUP again: the log says swapped in and the state is running (1) again.
# c) SIGKILL while the daemon writes its candump log: no temporary file is
#    left next to the log or in the writable folders the daemon uses, and
#    every line of the log is a whole candump frame line (29-bit id, 8 bytes).
set -euo pipefail
. "$CAMPLOC_ROOT/tests/qemu-bench/camplocd-lib.sh"
bench_vcan0
camp=$(bench_camp)
w=/tmp/s41
rm -rf "$w" && mkdir -p "$w"
cp "$camp/site.map" "$w/site.map"
bench_config "$w/rt.yaml" "$w/site.map" "$camp/drive" realtime socketcan

stdbuf -oL candump -D -L vcan0 >"$w/rt.log" 2>"$w/candump.err" &
dump=$!
camplocd -c "$w/rt.yaml" 2>"$w/rt.err" &
daemon=$!
bench_wait_for "$w/rt.err" "running:" 180
sleep 3
# --- a) link down and up ---
# t_down once the link is down (the command itself takes a while under TCG),
# t_up while it is still down.
ip link set vcan0 down
t_down=$(bench_now)
sleep 3
t_up=$(bench_now)
ip link set vcan0 up
sleep 4
kill -0 "$daemon" 2>/dev/null || { tail "$w/rt.err"; echo "FAIL: camplocd died while vcan0 was down"; exit 1; }
echo "vcan0 down at $t_down, up at $t_up; camplocd still running"
# --- b) SIGHUP with a corrupted map, then with the good one ---
cp "$w/site.map" "$w/site.map.good"
size=$(stat -c %s "$w/site.map")
printf 'corrupt!corrupt!' | dd of="$w/site.map" bs=1 seek=$((size / 2)) conv=notrunc status=none
t_hup=$(bench_now)
kill -HUP "$daemon"
bench_wait_for "$w/rt.err" "reload failed, keeping the current map" 60
grep "reload failed" "$w/rt.err"
sleep 3
kill -0 "$daemon" 2>/dev/null || { echo "FAIL: camplocd died after SIGHUP with a corrupted map"; exit 1; }
cp "$w/site.map.good" "$w/site.map"
t_hup2=$(bench_now)
kill -HUP "$daemon"
bench_wait_for "$w/rt.err" "reload: map .* swapped in" 120
sleep 3
t_term=$(bench_now)
kill -TERM "$daemon"
rc=0
wait "$daemon" || rc=$?
((rc == 0)) || { tail "$w/rt.err"; echo "FAIL: exit $rc after SIGTERM; expected 0"; exit 1; }
kill "$dump"
wait "$dump" || true
# One decoder run for the whole log (every camploc start costs seconds under TCG).
bench_decode "$w/rt.log" >"$w/rt.json"
jq -r --argjson d "$t_down" --argjson u "$t_up" '
    select(.message != null)
    | [(if .t < $d then "before" elif .t < $u then "down" else "after" end),
       (.t - $u), .message, (.signals.Counter // -1), (.signals.Uptime // -1),
       (.signals.EstimateAge // -1), (.t - $d)] | @tsv' "$w/rt.json" >"$w/a.tsv"
awk -F'\t' '{ n[$1]++ } END { for (k in n) printf "%s: %d frames\n", k, n[k] }' "$w/a.tsv"
indown=$(awk -F'\t' '$1 == "down"' "$w/a.tsv" | wc -l)
((indown == 0)) || { echo "FAIL: $indown frames received while vcan0 was down; expected none"; exit 1; }
resumed=$(awk -F'\t' '$1 == "after" && $2 < 3 && $3 == "LocalizationStatus"' "$w/a.tsv" | wc -l)
((resumed >= 5)) || { echo "FAIL: $resumed LocalizationStatus frames in the 3 s after up; expected at least 5"; exit 1; }
first_s=$(awk -F'\t' '$1 == "after" && $3 == "LocalizationStatus" { if (!t) t = $2 } END { print t }' "$w/a.tsv")
burst=$(awk -F'\t' -v f="$first_s" '$1 == "after" && $3 == "LocalizationStatus" && $2 < f + 1' "$w/a.tsv" | wc -l)
echo "after up: first LocalizationStatus $first_s s after up, $burst in the first second, $resumed in 3 s"
((burst <= 12)) || { echo "FAIL: $burst LocalizationStatus frames in the first second after up; expected at most 12 (10 Hz)"; exit 1; }
up_before=$(awk -F'\t' '$1 == "before" && $3 == "Heartbeat" { u = $5 } END { print u }' "$w/a.tsv")
up_after=$(awk -F'\t' '$1 == "after" && $3 == "Heartbeat" { print $5; exit }' "$w/a.tsv")
down_s=$(awk -v u="$t_up" -v d="$t_down" 'BEGIN { printf "%.2f", u - d }')
echo "heartbeat uptime: last before down $up_before s, first after up $up_after s (down ${down_s} s)"
[[ -n $up_before && -n $up_after ]] || { echo "FAIL: expected heartbeats before down and after up"; exit 1; }
awk -v a="$up_after" -v b="$up_before" -v d="$down_s" 'BEGIN { exit !(a >= b + d - 1) }' || {
    echo "FAIL: the first heartbeat after up is from uptime $up_after s; expected at least" \
        "$up_before + $down_s - 1 (a queued stale frame otherwise)"
    exit 1
}
c_before=$(awk -F'\t' '$1 == "before" && $3 == "LocalizationStatus" { c = $4 } END { print c }' "$w/a.tsv")
c_after=$(awk -F'\t' '$1 == "after" && $3 == "LocalizationStatus" { print $4; exit }' "$w/a.tsv")
echo "LocalizationStatus counter: $c_before before down, $c_after after up"
# Frames made while down were dropped, so the counters jump. One 4-bit counter
# alone would also continue when a multiple of 16 frames was dropped; the ~30
# LocalizationStatus and ~3 Heartbeat frames of the 3 s outage cannot both be
# multiples of 16, so at least one of the two must jump.
h_before=$(awk -F'\t' '$1 == "before" && $3 == "Heartbeat" { c = $4 } END { print c }' "$w/a.tsv")
h_after=$(awk -F'\t' '$1 == "after" && $3 == "Heartbeat" { print $4; exit }' "$w/a.tsv")
echo "Heartbeat counter: $h_before before down, $h_after after up"
[[ -n $c_before && -n $c_after && -n $h_before && -n $h_after ]] || {
    echo "FAIL: expected LocalizationStatus and Heartbeat frames before down and after up"
    exit 1
}
if ((c_after == (c_before + 1) % 16 && h_after == (h_before + 1) % 16)); then
    echo "FAIL: the LocalizationStatus and Heartbeat counters continued without a jump across" \
        "the outage; expected the frames made while vcan0 was down to be dropped (a queue was sent)"
    exit 1
fi
age_before=$(awk -F'\t' '$1 == "before" && $3 == "LocalizationStatus" && $6 > m { m = $6 } END { print m + 0 }' "$w/a.tsv")
age_after=$(awk -F'\t' '$1 == "after" && $2 < 4 && $3 == "LocalizationStatus" && $6 > m { m = $6 } END { print m + 0 }' "$w/a.tsv")
echo "largest EstimateAge: before down $age_before s, in the 4 s after up $age_after s"
awk -v a="$age_after" -v b="$age_before" 'BEGIN { exit !(a <= b + 0.5) }' || {
    echo "FAIL: a LocalizationStatus after up is $age_after s old; expected at most $age_before + 0.5 s"
    exit 1
}

degraded=$(jq -r --argjson h "$t_hup" --argjson g "$t_hup2" 'select(.message == "Heartbeat" and .t > $h and .t < $g) | .signals.DaemonState' "$w/rt.json" | grep -c '^3$' || true)
placed=$(jq -r --argjson h "$t_hup" --argjson g "$t_hup2" 'select(.message == "LocalizationStatus" and .t > $h + 1 and .t < $g) | .signals.PlaceId // empty' "$w/rt.json" | wc -l)
echo "after the failed reload: $degraded heartbeats with state degraded, $placed LocalizationStatus with a place"
((degraded >= 1)) || { echo "FAIL: no heartbeat with DaemonState degraded (3) after the failed reload"; exit 1; }
((placed >= 5)) || { echo "FAIL: $placed LocalizationStatus frames with a place after the failed reload; expected the old map to go on"; exit 1; }
state=$(jq -r --argjson h "$t_hup2" --argjson e "$t_term" 'select(.message == "Heartbeat" and .t > $h and .t < $e) | .signals.DaemonState' "$w/rt.json" | tail -n 1)
echo "after the good reload: heartbeat state $state"
((state == 1)) || { echo "FAIL: heartbeat state $state after a good reload; expected 1 (running)"; exit 1; }

# --- c) SIGKILL while writing the candump log ---
mkdir -p "$w/kill"
bench_config "$w/kill/kill.yaml" "$w/site.map" "$camp/drive" realtime candump "$w/kill/can.log"
camplocd -c "$w/kill/kill.yaml" 2>"$w/kill.err" &
daemon=$!
bench_wait_for "$w/kill.err" "running:" 180
sleep 3
kill -KILL "$daemon"
wait "$daemon" || true
ls -la "$w/kill"
leftover=$(find "$w/kill" /tmp /run -maxdepth 2 -newer "$w/kill/kill.yaml" \( -name '*.tmp*' -o -name '.#*' \) 2>/dev/null | wc -l)
((leftover == 0)) || { echo "FAIL: $leftover temporary files left after SIGKILL; expected none"; exit 1; }
lines=$(wc -l <"$w/kill/can.log")
[[ $(tail -c 1 "$w/kill/can.log" | od -An -c | tr -d ' ') == '\n' ]] || { echo "FAIL: the candump log ends inside a line"; exit 1; }
broken=$(grep -Evc '^\([0-9]+\.[0-9]{6}\) log0 [0-9A-F]{8}#[0-9A-F]{16}$' "$w/kill/can.log" || true)
((broken == 0)) || { grep -Ev '^\([0-9]+\.[0-9]{6}\) log0 [0-9A-F]{8}#[0-9A-F]{16}$' "$w/kill/can.log" | head -n 3; echo "FAIL: $broken lines of the log are not whole frames after SIGKILL"; exit 1; }
echo "after SIGKILL: $lines whole frames in the log, no temporary files"
echo "camplocd survives vcan0 down/up, a corrupted map on SIGHUP and SIGKILL"
