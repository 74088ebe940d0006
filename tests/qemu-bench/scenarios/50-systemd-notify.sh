# bench: systemd
# Scenario: with systemd as PID 1 in the guest, a Type=notify unit reaches
# "active" only after READY=1, and a unit that stops feeding a WatchdogSec=2
# watchdog is killed by systemd and restarted (Result=watchdog). This checks
# the mechanism with systemd-notify; the camplocd scenarios build on it.
set -euo pipefail
cat >/etc/systemd/system/bench-notify.service <<'UNIT'
[Service]
Type=notify
NotifyAccess=all
ExecStart=/bin/bash -c 'sleep 2; systemd-notify --ready --status="ready after 2 s"; exec sleep 600'
UNIT
cat >/etc/systemd/system/bench-watchdog.service <<'UNIT'
[Service]
Type=notify
NotifyAccess=all
WatchdogSec=2
Restart=on-failure
RestartSec=1
ExecStart=/bin/bash -c 'systemd-notify --ready; sleep 600'
UNIT
systemctl daemon-reload
t0=$(date +%s%N)
systemctl start bench-notify.service
t1=$(date +%s%N)
elapsed_ms=$(((t1 - t0) / 1000000))
echo "systemctl start returned after ${elapsed_ms} ms"
[[ $(systemctl is-active bench-notify.service) == active ]]
((elapsed_ms >= 1900)) || { echo "start returned before READY=1"; exit 1; }
systemctl show -p StatusText bench-notify.service | grep -q "ready after 2 s"

systemctl start bench-watchdog.service
sleep 5
systemctl show -p NRestarts -p Result bench-watchdog.service
restarts=$(systemctl show -p NRestarts --value bench-watchdog.service)
((restarts >= 1)) || { echo "the watchdog did not restart the unit"; exit 1; }
journalctl -u bench-watchdog.service --no-pager | grep -i "watchdog timeout" 
echo "systemd notify and watchdog work"
