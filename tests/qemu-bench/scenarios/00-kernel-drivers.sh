# Scenario: the guest kernel has the drivers the other scenarios rely on:
# a vcan interface carries a CAN_RAW frame from cansend to candump, and vivid
# gives a V4L2 capture node that streams.
set -euo pipefail
bench_modprobe can-raw
bench_modprobe vcan
ip link add dev vcan0 type vcan
ip link set vcan0 up
candump -n 1 -L vcan0 >/tmp/candump.log &
pid=$!
sleep 0.5
cansend vcan0 123#DEADBEEF
wait "$pid"
cat /tmp/candump.log
grep -q "vcan0 123#DEADBEEF" /tmp/candump.log

bench_modprobe vivid n_devs=1 node_types=0x101
v4l2-ctl --list-devices
dev=$(for d in /sys/class/video4linux/video*; do
    if grep -q "vivid" "$d/name" && [[ $(cat "$d/index") == 0 ]]; then echo "/dev/$(basename "$d")"; fi
done | head -n 1)
[[ -n "$dev" ]]
v4l2-ctl -d "$dev" --stream-mmap --stream-count=3 --stream-to=/tmp/frames.raw
test -s /tmp/frames.raw
echo "vcan and vivid work"
