# Scenario 3 (camera part): camplocd runs on vivid's looped capture node (as
# in 21-v4l2-daemon) and localizes; vivid's "Disconnect" button is pressed:
# its nodes go away as when a USB camera is unplugged (every ioctl on an open
# handle fails with ENODEV, opening fails). Within 1 s a heartbeat reports the
# camera not ok, the heartbeat never stops for more than 2.5 s (1 Hz; a tick
# of the loaded TCG guest takes up to 1.4 s), and camplocd keeps running. vivid brings its nodes back ("reconnect", same settings) once
# the last handle on them is closed; a holder keeps one open for 4 s, so the
# camera stays away that long. Then camplocd resumes by itself (the V4L2
# driver reopens with backoff; the writer is restarted): a heartbeat says the
# camera is ok again, and a LocalizationStatus with a place comes within 30 s
# of the writer feeding the drive again.
set -euo pipefail
. "$CAMPLOC_ROOT/tests/qemu-bench/vivid_loop.bash"
prep="$BENCH_SHARE/prep/22-v4l2-camera-loss"

bench_camplocd_on_vivid loss "$prep/site.map" "$prep/drive"
sleep 8
sleep 600 <"$cap" &  # holds the capture node open: no reconnect while it lives
holder=$!
camploc-bench-probe press-control --device "$cap" --name Disconnect >/tmp/press.out
cat /tmp/press.out
lost_ns=$(awk '/pressed/ {print $(NF - 1)}' /tmp/press.out)
wait "$play" || true  # the writer fails on the vanished output node
tail -n 1 /tmp/loss-play.err
sleep 4
kill -0 "$daemon"  # still running without its camera
back_ns=$(camploc-bench-probe now)
kill "$holder"
wait "$holder" 2>/dev/null || true
# Frames converted as they are due (--preload-mb 0): converting the whole
# drive up front takes over a minute in the TCG guest.
bench_play "$prep/drive" /tmp/loss-play2 --preload-mb 0
bench_wait_for /tmp/loss-daemon.log "camera back" 60 || true
sleep 6
kill -TERM "$daemon"
wait "$daemon"
kill -TERM "$play"
wait "$play" || true
grep -E "camera" /tmp/loss-daemon.log | awk '!seen[$0]++' | tail -n 8
cp /tmp/loss-can.log /tmp/loss-daemon.log "$BENCH_SHARE/results/" 2>/dev/null || true
camploc-bench-probe check-camera-loss --can /tmp/loss-can.log --lost-at "$lost_ns" \
    --back-at "$back_ns" --playing-at "$play_from_ns" --max-report-s 1.0 \
    --max-heartbeat-gap-s 2.5 --max-resume-s 30
echo "camplocd reported the lost camera, kept its heartbeat and resumed after its return"
