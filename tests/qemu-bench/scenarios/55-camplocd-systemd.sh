# bench: systemd
# Scenario 4: camplocd as the systemd service it ships as. The repository's
# systemd/camplocd.service and systemd/camploc.sysusers are installed
# unchanged into the guest's overlay (with the freshly built camplocd copied
# to the unit's /usr/bin/camplocd), the sysusers file creates the camploc
# user, and /etc/camploc/camplocd.yaml replays the camp of prepare-camp.sh in
# real time (the recording camera, looped) and publishes on vcan0 (SocketCAN).
# The unit's only change is a drop-in with a longer TimeoutStartSec (TCG).
# - `systemctl start camplocd` returns only after READY=1: when it returns the
#   unit is active and the journal already says the map is loaded, the camera
#   streams and CAN is open; the STATUS= line is set; camplocd publishes on
#   vcan0 (candump);
# - SIGSTOP of the daemon: the watchdog (WatchdogSec=5) kills it, systemd
#   restarts it (Result=watchdog in the journal, NRestarts 1) and it is active
#   again with a new main PID.
set -euo pipefail
. "$CAMPLOC_ROOT/tests/qemu-bench/camplocd-lib.sh"
bench_vcan0
camp=$(bench_camp)

# The service user and the unit, as the package installs them.
mkdir -p /etc/sysusers.d
install -m 0644 "$CAMPLOC_ROOT/systemd/camploc.sysusers" /etc/sysusers.d/camploc.conf
systemd-sysusers /etc/sysusers.d/camploc.conf
id camploc
install -m 0644 "$CAMPLOC_ROOT/systemd/camplocd.service" /etc/systemd/system/camplocd.service
install -m 0755 "$CAMPLOC_BUILD/daemon/camplocd" /usr/bin/camplocd
# The map and the drive where the unit may read them (the run folder shared
# from the host is root's only): the state directory.
mkdir -p /var/lib/camploc /etc/camploc
cp "$camp/site.map" /var/lib/camploc/site.map
cp -r "$camp/drive" /var/lib/camploc/drive
chown -R camploc:camploc /var/lib/camploc
bench_config /etc/camploc/camplocd.yaml /var/lib/camploc/site.map /var/lib/camploc/drive realtime socketcan
cat /etc/camploc/camplocd.yaml
# The bench's only change to the unit, a drop-in: the start-up timeout. Under
# TCG camplocd needs well over systemd's default 90 s to load and reach
# READY=1 (the first try, without it, ended "start operation timed out").
mkdir -p /etc/systemd/system/camplocd.service.d
cat >/etc/systemd/system/camplocd.service.d/bench.conf <<'UNIT'
[Service]
TimeoutStartSec=400
UNIT
systemctl daemon-reload

stdbuf -oL candump -L vcan0 >/tmp/s55-can.log &
dump=$!
t0=$(date +%s%N)
if ! systemctl start camplocd.service; then
    systemctl status --no-pager camplocd.service || true
    journalctl -u camplocd.service --no-pager | tail -n 30
    echo "FAIL: systemctl start camplocd failed"
    exit 1
fi
t1=$(date +%s%N)
state=$(systemctl is-active camplocd.service || true)
echo "systemctl start returned after $(((t1 - t0) / 1000000)) ms; unit $state"
journalctl -u camplocd.service --no-pager -o short-monotonic | tee /tmp/s55-journal1.txt | tail -n 12
[[ $state == active ]] || { echo "FAIL: unit $state after start; expected active"; exit 1; }
for what in "map .*places" "camera .* streaming" "CAN socketcan on vcan0"; do
    grep -Eq "$what" /tmp/s55-journal1.txt || {
        echo "FAIL: when start returned the journal did not say '$what' yet; expected READY=1 only after it"
        exit 1
    }
done
systemctl show -p StatusText -p MainPID -p NRestarts camplocd.service
status=$(systemctl show -p StatusText --value camplocd.service)
[[ -n $status ]] || { echo "FAIL: empty STATUS= text"; exit 1; }
sleep 3
frames=$(grep -c "vcan0 " /tmp/s55-can.log || true)
echo "candump: $frames frames from camplocd on vcan0"
((frames > 10)) || { echo "FAIL: $frames frames on vcan0 from the service; expected it to publish"; exit 1; }

pid=$(systemctl show -p MainPID --value camplocd.service)
echo "SIGSTOP to camplocd (PID $pid)"
kill -STOP "$pid"
restarted=0
for _ in $(seq 90); do
    sleep 1
    n=$(systemctl show -p NRestarts --value camplocd.service)
    now=$(systemctl show -p MainPID --value camplocd.service)
    if ((n >= 1)) && [[ $(systemctl is-active camplocd.service) == active && $now != "$pid" && $now != 0 ]]; then
        restarted=1
        break
    fi
done
systemctl show -p NRestarts -p Result -p MainPID -p ActiveState camplocd.service
journalctl -u camplocd.service --no-pager | tee /tmp/s55-journal2.txt | grep -Ei "watchdog|restart|Main process" || true
((restarted)) || { echo "FAIL: the stalled daemon was not killed and restarted within 90 s"; exit 1; }
grep -qi "watchdog timeout" /tmp/s55-journal2.txt || { echo "FAIL: no watchdog timeout in the journal"; exit 1; }
grep -q "Failed with result 'watchdog'" /tmp/s55-journal2.txt || { echo "FAIL: the unit did not fail with result 'watchdog'"; exit 1; }
systemctl stop camplocd.service
kill "$dump" 2>/dev/null || true
echo "camplocd under systemd: active after READY=1, killed by the watchdog when stalled and restarted"
