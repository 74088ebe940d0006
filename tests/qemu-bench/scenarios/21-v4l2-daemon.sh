# Scenario 2c: camplocd localizes a drive that reaches it through a real V4L2
# device. `camploc camera play --loop` feeds the drive rendered on the host
# (21-v4l2-daemon.prepare) into vivid's output node, paced by its
# timestamps; camplocd (V4L2 driver on vivid's looped capture node, real
# time at 10 Hz, both stages with the prepare hook's localizer settings, the
# tracker off, CAN in a candump log) runs for four passes and a bit.
# `camploc replay report --played-from-ns` matches each estimate to the
# frame the device showed at its capture time; frames the real-time path
# dropped have no estimate and are not counted. Passes when
# - the correct-place fraction of the estimated frames inside a place is at
#   least the lock-step run's (the same drive from the recording, on the
#   host) minus 0.10, and at least 30 % of the passes' frames have an
#   estimate;
# - at least one continuous pose (stage 2, PoseSource continuous) came
#   through, and the median position error of those is at most the
#   lock-step run's plus 1 m.
set -euo pipefail
. "$CAMPLOC_ROOT/tests/qemu-bench/vivid_loop.bash"
prep="$BENCH_SHARE/prep/21-v4l2-daemon"
read -r lock_frac lock_ok lock_n <"$prep/lockstep-fraction"
frames=$(($(wc -l <"$prep/drive/index.tsv") - 1))
rate=$(awk '/^frame_rate_hz:/ {print $2}' "$prep/drive/recording.yaml")
echo "lock-step reference (host): correct place $lock_ok of $lock_n estimated frames in a place ($lock_frac); drive $frames frames at $rate Hz"

bench_camplocd_on_vivid rt "$prep/site.map" "$prep/drive" "$(cat "$prep/localizer.yaml")"
passes=4
run_s=$(awk -v n="$frames" -v r="$rate" -v p="$passes" 'BEGIN { printf "%d", p * n / r + 3 }')
echo "camplocd running; letting it localize for $run_s s ($passes passes and 3 s)"
sleep "$run_s"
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
min_n=$(awk -v n="$frames" -v p="$passes" 'BEGIN { printf "%d", 0.3 * n * p }')
echo "real time through vivid: correct place $rt_ok of $rt_n estimated frames in a place ($rt_frac); need >= $min_frac (lock-step $lock_frac - 0.10) and >= $min_n frames"
if ((rt_n < min_n)); then
    echo "FAIL: $rt_n frames in a place with an estimate, expected at least $min_n (30 % of the passes' frames)"
    exit 1
fi
if awk -v a="$rt_frac" -v b="$min_frac" 'BEGIN { exit !(a < b) }'; then
    echo "FAIL: correct place $rt_frac in real time through vivid, expected at least $min_frac"
    exit 1
fi
echo "camplocd through vivid names the place as well as the lock-step run (within 0.10)"

# Stage 2: the continuous poses (PoseSource continuous) through vivid against
# the lock-step run's. Their median position error may exceed the lock-step
# one by at most 1 m: 0.8 m is one frame at 8 m/s, and the loop's capture
# stamps run about one played frame late (output queue and end-of-frame
# stamps), so a pose is scored against the next frame's truth; the rest is
# the scatter of a handful of poses.
awk -f "$CAMPLOC_ROOT/tests/qemu-bench/continuous-poses.awk" /tmp/rt.csv >/tmp/rt-continuous
read -r lock_cn lock_cmed lock_cp90 lock_c3 <"$prep/lockstep-continuous"
read -r rt_cn rt_cmed rt_cp90 rt_c3 </tmp/rt-continuous
# How many of them are, to 1 cm, a lock-step pose of the frame they are
# scored on or of one of the two before it (the same pixels, the same place).
same=$(awk -F, 'NR == FNR { if (FNR > 1 && $18 == "continuous") { x[$1] = $9; y[$1] = $10 } next }
    FNR > 1 && $18 == "continuous" {
        for (d = 0; d <= 2; d++) {
            k = $1 - d
            if ((k in x) && (x[k] - $9) ^ 2 + (y[k] - $10) ^ 2 <= 0.0001) { n++; break }
        }
    }
    END { print n + 0 }' "$prep/lockstep.csv" /tmp/rt.csv)
echo "continuous poses: lock-step $lock_cn (position error median $lock_cmed m, p90 $lock_cp90 m, $lock_c3 within 3 sigma); real time $rt_cn (median $rt_cmed m, p90 $rt_cp90 m, $rt_c3 within 3 sigma), $same of them a lock-step pose of that frame or the two before it"
echo "camplocd stage 2 in the guest: $(grep -o 'stage 2 p50[^)]*)[^)]*)' /tmp/rt-daemon.log | tail -n 1)"
if ((rt_cn < 1)); then
    echo "FAIL: no continuous pose through vivid in $passes passes, expected at least 1 (lock-step: $lock_cn in one pass)"
    exit 1
fi
max_med=$(awk -v m="$lock_cmed" 'BEGIN { printf "%.3f", m + 1.0 }')
if awk -v a="$rt_cmed" -v b="$max_med" 'BEGIN { exit !(a > b) }'; then
    echo "FAIL: continuous poses through vivid err by a median of $rt_cmed m, expected at most $max_med m (lock-step $lock_cmed m + 1 m)"
    exit 1
fi
echo "camplocd through vivid gives continuous poses as accurate as the lock-step run's (median within 1 m)"
