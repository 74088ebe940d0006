# Scenario 2b: recorded frames reach camploc's V4L2 capture driver through a
# real kernel device. `camploc camera play` (the V4L2 output writer) feeds a
# simulated 640x480 drive into vivid's output node, paced by its
# timestamps; vivid loops the output to its capture node (HDMI in and out,
# 640x480p60 timings, YUYV sRGB on both, loop_video=1, vivid's on-screen text
# off, the output streaming continuously); `camploc record` captures it with
# the V4L2 driver. Every
# captured frame must match a played frame: mean absolute difference at most
# 1.0 grey level against the played frame after our own YUYV encode+decode
# (the loop copies the bytes) and at most 6 against the original BGR frame
# (chroma subsampling); at least 80 % of the captured frames must match, at
# least 3 distinct played frames must appear, in the played order. It also
# prints the loop's lag: how long after a played frame was due the first
# capture showing it was stamped (not asserted: a time).
set -euo pipefail
bench_vivid
cap=$(bench_vivid_node vid-cap)
out=$(bench_vivid_node vid-out)
echo "vivid capture $cap, output $out"
v4l2-ctl -d "$cap" --set-input 3
v4l2-ctl -d "$out" --set-output 1
v4l2-ctl -d "$cap" --set-dv-bt-timings index=0
v4l2-ctl -d "$out" --set-dv-bt-timings index=0
v4l2-ctl -d "$cap" --set-fmt-video width=640,height=480,pixelformat=YUYV,colorspace=srgb
v4l2-ctl -d "$out" --set-fmt-video-out width=640,height=480,pixelformat=YUYV,colorspace=srgb
v4l2-ctl -d "$cap" -c loop_video=1
# vivid draws its on-screen text (time, sequence, control values) over every
# captured frame, looped ones included (vivid_fillbuff writes it after
# vivid_copy_buffer): a box at x 16..439, y 16..143 that made every captured
# frame differ from the played one by a mean of ~20 grey levels. Off:
v4l2-ctl -d "$cap" -c osd_text_mode=2
v4l2-ctl -d "$cap" --get-fmt-video | grep -E "Width/Height|Pixel Format"

# The simulated drive was rendered on the host (20-v4l2-loop.prepare):
# rendering is slow under TCG.
drive="$BENCH_SHARE/prep/20-v4l2-loop/drive"
grep -E "^(source|width_px|height_px|frame_rate_hz):" "$drive/recording.yaml"
rm -rf /tmp/loop-cap

camploc camera play "$drive" --device "$out" --loop --duration 600 >/tmp/play.out 2>/tmp/play.err &
play=$!
for _ in $(seq 240); do
    grep -q -- "->" /tmp/play.err 2>/dev/null && break
    sleep 0.5
done
cat /tmp/play.err
sleep 1
camploc record --driver v4l2 --device "$cap" --width 640 --height 480 --pixel-format yuyv \
    --frames 20 --out /tmp/loop-cap
kill -TERM "$play"
wait "$play"
cat /tmp/play.out
grep -q "played .* buffers queued" /tmp/play.out
# Both sides' full formats (colorspace, Y'CbCr encoding, quantization), and
# the capture kept with the results (bench.sh keeps them when a scenario fails).
v4l2-ctl -d "$cap" --get-fmt-video
v4l2-ctl -d "$out" --get-fmt-video-out
cp -r /tmp/loop-cap "$BENCH_SHARE/results/20-v4l2-loop-capture"
camploc-bench-probe check-recording /tmp/loop-cap --width 640 --height 480 --min-frames 20
play_from=$(awk '/playing from monotonic/ {print $4; exit}' /tmp/play.out)
camploc-bench-probe compare "$drive" /tmp/loop-cap --max-roundtrip-mad 1.0 --max-mad 6 \
    --min-matched 0.8 --min-distinct 3 --played-from-ns "$play_from"

# camplocd on this loop: 21-v4l2-daemon (and 22-v4l2-camera-loss).
echo "vivid output-to-capture loop carries the played recording"
