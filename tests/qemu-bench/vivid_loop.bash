# Sourced by the scenarios that run camplocd on vivid's output-to-capture
# loop (21-v4l2-daemon, 22-v4l2-camera-loss).
#
# bench_vivid_loop: (re)loads vivid with a single HDMI input and a single HDMI
# output, sets 640x480p60 timings and 640x480 YUYV sRGB on both nodes, loops
# the output to the capture node, and turns vivid's on-screen text off (vivid
# draws it over every captured frame, looped ones included); sets $cap and
# $out to the nodes. camplocd is pointed at the symlink /tmp/bench-camera,
# made only once the loop is set up (bench_camera_link), so a daemon
# reopening the camera after a loss never grabs the node half configured.
bench_vivid_loop() {
    local i
    for i in $(seq 10); do
        lsmod | grep -q '^vivid ' || break
        bench_modprobe -r vivid && break
        echo "vivid still in use: $(lsmod | grep '^vivid '); holders:" \
            "$(ls -l /proc/[0-9]*/fd/* 2>/dev/null | grep /dev/video | awk '{print $9, $11}')"
        sleep 1
    done
    bench_vivid num_inputs=1 input_types=0x3 num_outputs=1 output_types=0x1
    echo "video nodes: $(cd /sys/class/video4linux && for d in video*; do printf '%s=%s ' "$d" "$(cat "$d/name")"; done)"
    cap=$(bench_vivid_node vid-cap)
    out=$(bench_vivid_node vid-out)
    v4l2-ctl -d "$cap" --set-dv-bt-timings index=0
    v4l2-ctl -d "$out" --set-dv-bt-timings index=0
    v4l2-ctl -d "$cap" --set-fmt-video width=640,height=480,pixelformat=YUYV,colorspace=srgb
    v4l2-ctl -d "$out" --set-fmt-video-out width=640,height=480,pixelformat=YUYV,colorspace=srgb
    v4l2-ctl -d "$cap" -c loop_video=1 -c osd_text_mode=2
    echo "vivid loop: capture $cap, output $out (HDMI 640x480p60 YUYV, loop on, OSD off)"
}
bench_camera_link() { ln -sfn "$cap" /tmp/bench-camera; }

# bench_camplocd_config FILE CAN MAP [LOCALIZER] [EXTRA]: camplocd on
# /tmp/bench-camera in real time (10 Hz). CAN is the candump log its output
# goes to, or socketcan:IFACE for SocketCAN on IFACE; LOCALIZER is the
# configuration's localizer mapping (default stage 1 only); EXTRA is YAML
# appended as it is (an odometry: section).
bench_camplocd_config() {
    local can="  transport: candump
  log: {output: $2}"
    if [[ $2 == socketcan:* ]]; then
        can="  transport: socketcan
  interface: ${2#socketcan:}"
    fi
    cat >"$1" <<CONF
log: {level: info}
loop: {rate_hz: 10}
map: $3
camera:
  driver: v4l2
  width_px: 640
  height_px: 480
  v4l2:
    device: /tmp/bench-camera
    pixel_format: yuyv
    buffers: 4
    reopen_initial_ms: 100
    reopen_max_ms: 800
can:
$can
localizer: ${4:-{stage2: false\}}
${5:-}
CONF
}

# bench_play DRIVE LOG [OPTION...]: `camploc camera play --loop` into $out in
# the background (pid in $play), waiting until it has started; sets
# $play_from_ns to the CLOCK_MONOTONIC start of its first pass.
bench_play() {
    camploc camera play "$1" --device "$out" --loop --duration 900 "${@:3}" >"$2.out" \
        2>"$2.err" &
    play=$!
    local i
    for i in $(seq 240); do
        grep -q "playing from monotonic" "$2.out" 2>/dev/null && break
        kill -0 "$play" 2>/dev/null || break
        sleep 0.5
    done
    cat "$2.err" "$2.out"
    play_from_ns=$(awk '/playing from monotonic/ {print $4; exit}' "$2.out")
    [[ -n $play_from_ns ]]
}

# bench_wait_for FILE PATTERN SECONDS: until PATTERN is in FILE.
bench_wait_for() {
    local i
    for i in $(seq $(($3 * 2))); do
        grep -q -- "$2" "$1" 2>/dev/null && return 0
        sleep 0.5
    done
    echo "bench: '$2' not in $1 within $3 s" >&2
    return 1
}

# bench_camplocd_on_vivid NAME MAP DRIVE [LOCALIZER]: the loop and the camera
# link, a configuration /tmp/NAME.yaml (LOCALIZER as in
# bench_camplocd_config) whose CAN log is /tmp/NAME-can.log, the writer
# feeding DRIVE (bench_play, output /tmp/NAME-play.*), then camplocd (log
# /tmp/NAME-daemon.log, pid in $daemon) until it logs "running:".
bench_camplocd_on_vivid() {
    bench_vivid_loop
    bench_camera_link
    bench_camplocd_config "/tmp/$1.yaml" "/tmp/$1-can.log" "$2" "${4:-}"
    rm -f "/tmp/$1-can.log"
    bench_play "$3" "/tmp/$1-play"
    camplocd -c "/tmp/$1.yaml" >"/tmp/$1-daemon.log" 2>&1 &
    daemon=$!
    bench_wait_for "/tmp/$1-daemon.log" "running:" 120
}
