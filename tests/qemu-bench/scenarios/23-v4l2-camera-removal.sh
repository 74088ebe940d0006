# Camera removal: the V4L2 camera goes away under a streaming camplocd the
# way a USB camera does when unplugged, its driver module is unloaded and
# loaded again, and camplocd finds the new device by itself.
# camplocd streams vivid's webcam capture node (320x180 YUYV, 10 Hz, stage 1
# on the camp of prepare-camp.sh, CAN in a candump log; its log lines are
# stamped on arrival with the guest's wall clock). `rmmod vivid` is tried
# first: the kernel refuses it while a handle on the node is open ("in use"),
# so the device is removed by unbinding vivid's platform device (sysfs
# .../drivers/vivid/unbind: the nodes vanish, every ioctl on the open handle
# fails, as on a USB unplug); once camplocd has closed the dead handle,
# `rmmod vivid` succeeds, and 2 s later `modprobe vivid` makes the node again.
# Passes when the log says "camera lost" within 1 s of the removal, a
# heartbeat (CAN log) says the camera is not ok, the log says "camera back"
# within 15 s of the modprobe, a heartbeat after that says the camera is ok,
# and the same camplocd process ran throughout (SIGTERM exits 0).
set -euo pipefail
. "$CAMPLOC_ROOT/tests/qemu-bench/camplocd-lib.sh"
camp=$(bench_camp)
w=/tmp/s23
rm -rf "$w" && mkdir -p "$w"
bench_vivid
cap=$(bench_vivid_node vid-cap)
cat >"$w/cam.yaml" <<CONF
log: {level: info}
loop: {rate_hz: 10}
map: $camp/site.map
camera:
  driver: v4l2
  width_px: 320
  height_px: 180
  v4l2:
    device: $cap
    pixel_format: yuyv
    buffers: 4
    reopen_initial_ms: 100
    reopen_max_ms: 800
can:
  transport: candump
  log: {output: $w/can.log}
localizer: {stage2: false}
CONF
# Each line of the daemon's log, stamped when it arrives (bash's
# EPOCHREALTIME: no process per line), through a FIFO (the guest's chroot has
# no /dev/fd for a process substitution).
stamp() { while IFS= read -r line; do printf '%s %s\n' "$EPOCHREALTIME" "$line"; done; }
mkfifo "$w/log.fifo"
stamp <"$w/log.fifo" >"$w/daemon.log" &
camplocd -c "$w/cam.yaml" 2>"$w/log.fifo" &
daemon=$!
bench_wait_for "$w/daemon.log" "running:" 180
sleep 4
kill -0 "$daemon"
if rmmod vivid 2>"$w/rmmod.err"; then
    echo "FAIL: rmmod vivid succeeded while camplocd streamed from it (expected the kernel to refuse)"
    exit 1
fi
echo "rmmod under a streaming camplocd: $(cat "$w/rmmod.err")"
t_remove=$EPOCHREALTIME
echo vivid.0 >/sys/bus/platform/drivers/vivid/unbind
echo "vivid.0 unbound at $t_remove: $(ls /dev/video* 2>/dev/null | wc -l) video nodes left"
unloaded=0
for i in $(seq 60); do
    if rmmod vivid 2>/dev/null; then
        unloaded=1
        break
    fi
    sleep 0.5
done
((unloaded)) || { echo "FAIL: vivid still in use 30 s after the removal: $(lsmod | grep '^vivid ')"; exit 1; }
echo "rmmod vivid succeeded $(awk -v a="$EPOCHREALTIME" -v b="$t_remove" 'BEGIN { printf "%.1f", a - b }') s after the removal"
sleep 2
kill -0 "$daemon" || { echo "FAIL: camplocd exited without its camera"; exit 1; }
t_back=$EPOCHREALTIME
bench_modprobe vivid n_devs=1 node_types=0x101
[[ -e $cap ]] || sleep 1
echo "modprobe vivid at $t_back: $(ls /dev/video*)"
bench_wait_for "$w/daemon.log" "camera back" 30 || true
sleep 3
kill -TERM "$daemon"
rc=0
wait "$daemon" || rc=$?
sleep 0.5
cp "$w/daemon.log" "$BENCH_SHARE/results/23-daemon.log" 2>/dev/null || true
cp "$w/can.log" "$BENCH_SHARE/results/23-can.log" 2>/dev/null || true
grep -E "camera|CAN" "$w/daemon.log" | awk '{ $1 = ""; print }' | awk '!seen[$0]++' | tail -n 8
((rc == 0)) || { echo "FAIL: camplocd exited $rc after SIGTERM; expected 0 (it ran throughout)"; exit 1; }

lost=$(awk -v r="$t_remove" '$1 >= r && /camera lost/ { print $1; exit }' "$w/daemon.log")
back=$(awk -v b="$t_back" '$1 >= b && /camera back/ { print $1; exit }' "$w/daemon.log")
[[ -n $lost ]] || { echo "FAIL: the log never said \"camera lost\" after the removal"; exit 1; }
lost_s=$(awk -v a="$lost" -v b="$t_remove" 'BEGIN { printf "%.3f", a - b }')
echo "camera lost logged $lost_s s after the removal"
awk -v d="$lost_s" 'BEGIN { exit !(d <= 1.0) }' || {
    echo "FAIL: the removal was logged $lost_s s after it happened; expected within 1 s"
    exit 1
}
[[ -n $back ]] || { echo "FAIL: the log never said \"camera back\" after modprobe vivid"; exit 1; }
back_s=$(awk -v a="$back" -v b="$t_back" 'BEGIN { printf "%.3f", a - b }')
echo "camera back logged $back_s s after modprobe vivid"
awk -v d="$back_s" 'BEGIN { exit !(d <= 15.0) }' || {
    echo "FAIL: the camera came back $back_s s after modprobe; expected within 15 s"
    exit 1
}
# CameraState of each heartbeat in order (0 ok): ok, then not ok, then ok.
bench_decode "$w/can.log" | jq -r 'select(.message == "Heartbeat") | .signals.CameraState' >"$w/hb.txt"
seq_states=$(awk '{ s = ($1 == 0) ? "ok" : "not-ok"; if (s != last) { printf "%s ", s; last = s } }' "$w/hb.txt")
echo "heartbeat camera states: $seq_states($(wc -l <"$w/hb.txt") heartbeats)"
[[ $seq_states == *"ok not-ok ok"* ]] || {
    echo "FAIL: heartbeats say \"$seq_states\"; expected ok, then not ok, then ok again"
    exit 1
}
echo "camplocd reported the removed camera within 1 s and reopened it after modprobe, without a restart"
