# Scenario: the drive system's odometry on vcan0 while camplocd runs in real
# time through vivid. camplocd as in 21-v4l2-daemon (V4L2 on vivid's looped
# capture node, 10 Hz, both stages, the tracker on), but on SocketCAN vcan0
# with an `odometry: {protocol: j1939}` section; `canplayer` plays the
# route's CCVS1 and VDC2 (43-camplocd-odometry.prepare: 50 Hz, one 60 m/s
# wheel speed 8 s in) onto vcan0 at the log's own pace, and a live `camploc
# can decode --interface vcan0` records what camplocd publishes. Passes when
# TrackerStatus OdometryState says
# - stale (2) before the first message (none yet),
# - ok (1) within 1 s of canplayer starting,
# - out of range (3) on some tick while the log plays (the wild value, which
#   lasts one sample, is reported on the tick it came in),
# - ok again after it, and stale again within 1 s of canplayer's end;
# and the daemon logs "odometry: ok (was stale)" and the out-of-range value,
# and exits 0 on SIGTERM.
set -euo pipefail
. "$CAMPLOC_ROOT/tests/qemu-bench/camplocd-lib.sh"
. "$CAMPLOC_ROOT/tests/qemu-bench/vivid_loop.bash"
prep="$BENCH_SHARE/prep/43-camplocd-odometry"
w=/tmp/s43
rm -rf "$w" && mkdir -p "$w"
bench_vcan0
n=$(grep -c '^(' "$prep/odometry.log")
echo "odometry log: $n frames ($(head -n 1 "$prep/odometry.log") ... $(tail -n 1 "$prep/odometry.log"))"

bench_vivid_loop
bench_camera_link
bench_camplocd_config "$w/rt.yaml" socketcan:vcan0 "$prep/site.map" \
    "{stage2: true, stage2_budget_ms: 1000, tracker: true}" "odometry: {protocol: j1939}"
bench_play "$prep/drive" "$w/play"
stdbuf -oL camploc can decode --interface vcan0 --json >"$w/live.json" 2>"$w/live.err" &
live=$!
sleep 1
camplocd -c "$w/rt.yaml" >"$w/daemon.log" 2>&1 &
daemon=$!
bench_wait_for "$w/daemon.log" "running:" 120
grep "running:" "$w/daemon.log"
# TrackerStatus lines: guest time and OdometryState.
states() {
    jq -r 'select(.message == "TrackerStatus") | "\(.t) \(.signals.OdometryState)"' \
        "$w/live.json" 2>/dev/null || true
}
for _ in $(seq 60); do
    [[ -n $(states) ]] && break
    sleep 0.5
done
before=$(states | tail -n 1 | cut -d' ' -f2)
echo "OdometryState before any odometry message: $before"
[[ $before == 2 ]] || { tail "$w/daemon.log"; echo "FAIL: OdometryState '$before' before the first message; expected 2 (stale: none yet)"; exit 1; }
t0=$(date +%s.%N)
canplayer -I "$prep/odometry.log" vcan0=can0
echo "canplayer played $n frames in $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s"
sleep 2
kill -TERM "$daemon"
rc=0
wait "$daemon" || rc=$?
kill -TERM "$play"
wait "$play" || true
sleep 0.5
kill "$live"
wait "$live" || true
grep -E "odometry|stopped after" "$w/daemon.log" || true
cp "$w/daemon.log" "$w/live.json" "$BENCH_SHARE/results/" 2>/dev/null || true
((rc == 0)) || { echo "FAIL: exit $rc after SIGTERM; expected 0"; exit 1; }
states >"$w/states"
# canplayer's start and end on the decoder's own clock: its first and last
# CCVS1 / VDC2 frame as the live decoder received them.
jq -r 'select(.pgn == 65265 or .pgn == 61449) | .t' "$w/live.json" >"$w/odometry-times"
t_play=$(head -n 1 "$w/odometry-times")
t_end=$(tail -n 1 "$w/odometry-times")
echo "odometry frames on vcan0 (live decoder): $(wc -l <"$w/odometry-times"), from $t_play s to $t_end s"
[[ -n $t_play ]] || { echo "FAIL: the live decoder saw none of canplayer's frames"; exit 1; }
# The first ok after canplayer started, the first out of range, the first
# stale after the last ok, each as seconds from canplayer's start or end.
# (No process substitution: the guest has no /dev/fd.)
awk -v p="$t_play" -v e="$t_end" '
    $1 >= p && $2 == 1 && ok == "" { ok = $1 - p }
    $1 >= p && $2 == 3 && wild == "" { wild = $1 - p }
    wild != "" && $2 == 1 && again == "" { again = $1 - p }
    $1 >= e && $2 == 2 && stale == "" { stale = $1 - e }
    END { printf "%s %s %s %s\n", (ok == "" ? "none" : ok), (wild == "" ? "none" : wild),
                 (again == "" ? "none" : again), (stale == "" ? "none" : stale) }' "$w/states" \
    >"$w/times"
read -r ok_after wild_at ok_again stale_after <"$w/times"
echo "TrackerStatus OdometryState: ok $ok_after s after canplayer started, out of range at $wild_at s, ok again at $ok_again s, stale $stale_after s after it ended"
echo "OdometryState sequence (repeats folded): $(cut -d' ' -f2 "$w/states" | uniq | tr '\n' ' ')"
[[ $ok_after != none ]] && awk -v a="$ok_after" 'BEGIN { exit !(a <= 1.0) }' ||
    { echo "FAIL: OdometryState ok $ok_after s after canplayer started; expected within 1 s"; exit 1; }
[[ $wild_at != none ]] || { echo "FAIL: no TrackerStatus said out of range (3); expected the 60 m/s sample's tick to"; exit 1; }
[[ $ok_again != none ]] || { echo "FAIL: OdometryState not ok again after the wild value"; exit 1; }
[[ $stale_after != none ]] && awk -v a="$stale_after" 'BEGIN { exit !(a <= 1.0) }' ||
    { echo "FAIL: OdometryState stale $stale_after s after canplayer ended; expected within 1 s"; exit 1; }
grep -q "odometry: ok (was stale)" "$w/daemon.log" ||
    { echo "FAIL: the daemon did not log 'odometry: ok (was stale)'"; exit 1; }
grep -Eq "odometry: (speed out-of-range|out-of-range since the last tick)" "$w/daemon.log" ||
    { echo "FAIL: the daemon did not log the out-of-range speed ('odometry: ... out-of-range')"; exit 1; }
echo "camplocd receives the drive system's odometry on vcan0 in real time, and reports its faults"
