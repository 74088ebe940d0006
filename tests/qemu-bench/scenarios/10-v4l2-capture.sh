# Scenario 2a: camploc's V4L2 driver against vivid's capture node.
# - `camploc cameras` lists the vivid node with its formats;
# - `camploc record` (driver "v4l2") records at two sizes and two pixel
#   formats: 640x480 YUYV and 320x180 RGB24; the recording index must have
#   increasing sequence numbers, monotonic capture times and frames of the
#   requested size (camploc-bench-probe check-recording);
# - a consumer that stalls 200 ms after each frame of a 25 Hz stream loses
#   frames: the driver's framesDropped must be positive and equal the
#   sequence gaps of the frames it handed out; without a stall the count
#   must still equal the gaps (camploc-bench-probe stall).
set -euo pipefail
bench_vivid
cap=$(bench_vivid_node vid-cap)
echo "vivid capture node: $cap"
v4l2-ctl -d "$cap" --list-formats
camploc cameras --all | tee /tmp/cameras.txt
grep -q "v4l2: $cap .*vivid" /tmp/cameras.txt
grep -q "^    YUYV (YUYV 4:2:2): .*640x480" /tmp/cameras.txt

rm -rf /tmp/rec-yuyv /tmp/rec-rgb
camploc record --driver v4l2 --device "$cap" --width 640 --height 480 --pixel-format yuyv \
    --rate 25 --frames 12 --out /tmp/rec-yuyv
camploc record --driver v4l2 --device "$cap" --width 320 --height 180 --pixel-format rgb24 \
    --rate 25 --frames 12 --out /tmp/rec-rgb
grep -E "^source:" /tmp/rec-yuyv/recording.yaml /tmp/rec-rgb/recording.yaml
camploc-bench-probe check-recording /tmp/rec-yuyv --width 640 --height 480 --min-frames 12
camploc-bench-probe check-recording /tmp/rec-rgb --width 320 --height 180 --min-frames 12

camploc-bench-probe stall --device "$cap" --width 640 --height 480 --pixel-format yuyv \
    --rate 25 --frames 6 --stall-ms 0
camploc-bench-probe stall --device "$cap" --width 320 --height 180 --pixel-format rgb24 \
    --rate 25 --frames 6 --stall-ms 200
echo "v4l2 capture from vivid works"
