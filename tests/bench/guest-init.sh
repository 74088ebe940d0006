#!/bin/sh
# PID 1 of the bench guest (busybox). Mounts the host's root read-only over
# virtio-9p, the run folder writable, and runs guest-main.sh chrooted into the
# host root, so the host's binaries and libraries run unchanged. Powers off.
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for m in netfs fscache 9pnet 9p virtio_ring virtio 9pnet_virtio virtio_pci_modern_dev \
         virtio_pci_legacy_dev virtio_pci; do
    [ -f /modules/$m.ko ] && insmod /modules/$m.ko 2>/dev/null
done
if ! mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=512000 host /host; then
    echo "bench-guest: cannot mount the host root" >/dev/console
    poweroff -f
fi
mount -t proc proc /host/proc
mount -t sysfs sys /host/sys
mount -t devtmpfs dev /host/dev
mount -t tmpfs tmp /host/tmp
mount -t tmpfs run /host/run
mkdir -p /host/run/bench
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 bench /host/run/bench
chroot /host /bin/bash /run/bench/guest-main.sh >/host/run/bench/guest-main.log 2>&1
sync
umount /host/run/bench 2>/dev/null
poweroff -f
