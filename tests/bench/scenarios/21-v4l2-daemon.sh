# Scenario 2c: camplocd localizes a drive that reaches it through a real V4L2
# device. `camploc camera play --loop` feeds the drive rendered on the host
# (21-v4l2-daemon.prepare) into vivid's output node, paced by its
# timestamps; camplocd (V4L2 driver on vivid's looped capture node, real
# time at 10 Hz, stage 1, CAN in a candump log) runs for one pass and a bit.
# `camploc replay report --played-from-ns` matches each estimate to the frame
# the device showed at its capture time; frames the real-time path dropped
# have no estimate and are not counted. The correct-place fraction of the
# estimated frames inside a place must be at least the lock-step run's (the
# same drive from the recording, on the host) minus 0.10, and at least 30 %
# of a pass's frames must have an estimate.
set -euo pipefail
. "$CAMPLOC_ROOT/tests/bench/vivid_loop.bash"
prep="$BENCH_SHARE/prep/21-v4l2-daemon"
read -r lock_frac lock_ok lock_n <"$prep/lockstep-fraction"
frames=$(($(wc -l <"$prep/drive/index.tsv") - 1))
rate=$(awk '/^frame_rate_hz:/ {print $2}' "$prep/drive/recording.yaml")
echo "lock-step reference (host): correct place $lock_ok of $lock_n estimated frames in a place ($lock_frac); drive $frames frames at $rate Hz"

bench_camplocd_on_vivid rt "$prep/site.map" "$prep/drive"
pass_s=$(awk -v n="$frames" -v r="$rate" 'BEGIN { printf "%d", n / r + 3 }')
echo "camplocd running; letting it localize for $pass_s s (one pass and 3 s)"
sleep "$pass_s"
kill -TERM "$daemon"
wait "$daemon"
kill -TERM "$play"
wait "$play" || true
cat /tmp/rt-play.out
tail -n 5 /tmp/rt-daemon.log
cp /tmp/rt-can.log /tmp/rt-daemon.log "$BENCH_SHARE/results/" 2>/dev/null || true

camploc replay report --can /tmp/rt-can.log --recording "$prep/drive" --map "$prep/site.map" \
    --played-from-ns "$play_from_ns" --kidnap-jump-m 1000000 --csv /tmp/rt.csv
# (No process substitution: the guest has no /dev/fd.)
awk -F, 'NR > 1 && $6 >= 0 && $7 != "" { n++; ok += $12 }
    END { if (n == 0) print "0 0 0"; else printf "%.4f %d %d\n", ok / n, ok, n }' /tmp/rt.csv \
    >/tmp/rt-fraction
read -r rt_frac rt_ok rt_n </tmp/rt-fraction
min_frac=$(awk -v f="$lock_frac" 'BEGIN { printf "%.4f", f - 0.10 }')
min_n=$(awk -v n="$frames" 'BEGIN { printf "%d", 0.3 * n }')
echo "real time through vivid: correct place $rt_ok of $rt_n estimated frames in a place ($rt_frac); need >= $min_frac (lock-step $lock_frac - 0.10) and >= $min_n frames"
if ((rt_n < min_n)); then
    echo "FAIL: $rt_n frames in a place with an estimate, expected at least $min_n (30 % of a pass)"
    exit 1
fi
if awk -v a="$rt_frac" -v b="$min_frac" 'BEGIN { exit !(a < b) }'; then
    echo "FAIL: correct place $rt_frac in real time through vivid, expected at least $min_frac"
    exit 1
fi
echo "camplocd through vivid localizes as well as the lock-step run (within 0.10)"
