#!/bin/sh
# PID 1 of the bench guest (busybox). Mounts the host's root read-only over
# virtio-9p and the run folder writable, then either
#  - (bench.mode=chroot, the default) runs guest-main.sh chrooted into the
#    host root, so the host's binaries and libraries run unchanged, and powers
#    off; or
#  - (bench.mode=systemd) puts a tmpfs overlay over the host root, installs
#    bench.target/bench.service there and switch_roots into systemd as PID 1;
#    bench.service runs guest-main.sh and powers the guest off.
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for m in netfs fscache 9pnet 9p virtio_ring virtio 9pnet_virtio virtio_pci_modern_dev \
         virtio_pci_legacy_dev virtio_pci overlay; do
    [ -f /modules/$m.ko ] && insmod /modules/$m.ko 2>/dev/null
done
mode=chroot
for arg in $(cat /proc/cmdline); do
    case "$arg" in bench.mode=*) mode=${arg#bench.mode=} ;; esac
done
ninep="trans=virtio,version=9p2000.L,msize=512000"

if [ "$mode" = systemd ]; then
    mkdir -p /lower /rw /newroot
    # cache=loose, as in the chroot boot below: without it camplocd under
    # systemd logged nothing within the unit's 90 s start timeout.
    mount -t 9p -o $ninep,ro,cache=loose host /lower || { echo "bench-guest: no host root" >/dev/console; poweroff -f; }
    mount -t tmpfs rw /rw
    mkdir -p /rw/upper /rw/work
    mount -t overlay overlay -o lowerdir=/lower,upperdir=/rw/upper,workdir=/rw/work /newroot
    mkdir -p /newroot/bench
    mount -t 9p -o $ninep bench /newroot/bench
    u=/newroot/etc/systemd/system
    cat >$u/bench.target <<'UNIT'
[Unit]
Description=camploc bench
Requires=bench.service
After=bench.service
AllowIsolate=yes
UNIT
    cat >$u/bench.service <<'UNIT'
[Unit]
Description=camploc bench scenarios
After=basic.target dbus.socket
Wants=dbus.socket
[Service]
Type=oneshot
Environment=BENCH_SHARE=/bench
ExecStart=/bin/bash /bench/guest-main.sh
StandardOutput=file:/bench/guest-main.log
StandardError=inherit
TimeoutStartSec=infinity
ExecStartPost=/bin/systemctl poweroff --force --force
UNIT
    # The host root may carry a container marker (/.dockerenv); systemd would
    # then think it runs in a container and ignore the kernel command line.
    rm -f /newroot/.dockerenv /newroot/run/.containerenv
    # /tmp stays the host's (through the overlay): the checkout under test may
    # live there. Stop systemd-tmpfiles from emptying it at boot (an empty
    # /etc/tmpfiles.d/tmp.conf overrides Debian's "D /tmp" rule); /var/tmp
    # gets a fresh tmpfs.
    mkdir -p /newroot/etc/tmpfiles.d
    : >/newroot/etc/tmpfiles.d/tmp.conf
    mount -t tmpfs vartmp /newroot/var/tmp
    umount /proc /sys /dev 2>/dev/null
    exec switch_root /newroot /lib/systemd/systemd --unit=bench.target
fi

mkdir -p /host
# cache=loose: the host root is read-only for the guest and does not change
# during a run, so the guest may cache it; without it every page fault of a
# binary or library is a 9p round trip under TCG (a large binary took over a
# minute to start).
if ! mount -t 9p -o $ninep,ro,cache=loose host /host; then
    echo "bench-guest: cannot mount the host root" >/dev/console
    poweroff -f
fi
mount -t proc proc /host/proc
mount -t sysfs sys /host/sys
mount -t devtmpfs dev /host/dev
# A writable /tmp that still shows the host's: the checkout under test may
# live in the host's /tmp, so a plain tmpfs there would hide it.
mkdir -p /rwtmp
mount -t tmpfs rwtmp /rwtmp
mkdir -p /rwtmp/upper /rwtmp/work
mount -t overlay tmpoverlay -o lowerdir=/host/tmp,upperdir=/rwtmp/upper,workdir=/rwtmp/work /host/tmp
mount -t tmpfs run /host/run
mkdir -p /host/run/bench
mount -t 9p -o $ninep bench /host/run/bench
BENCH_SHARE=/run/bench chroot /host /bin/bash /run/bench/guest-main.sh >/host/run/bench/guest-main.log 2>&1
sync
umount /host/run/bench 2>/dev/null
poweroff -f
