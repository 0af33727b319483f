#!/bin/bash
# PID 1 of the User-Mode Linux guest (tools/vcan_guest.sh): the host's root
# is already mounted over hostfs; this brings up what the tests need (proc,
# sys, /dev/shm, lo, the CAN modules of the UML package and vcan0), runs the
# job the kernel command line names and powers off. Its own messages go to
# the console, which the harness shows when the job did not run.
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
export HILSIM_IN_GUEST=uml
mount -t proc proc /proc
job=$(sed -n 's/.*hilsim_job=\([^ ]*\).*/\1/p' /proc/cmdline)
mount -t sysfs sys /sys
mountpoint -q /dev || mount -t devtmpfs dev /dev  # the UML kernel mounts it itself (DEVTMPFS_MOUNT)
mkdir -p /dev/shm && mount -t tmpfs -o mode=1777 shm /dev/shm  # POSIX semaphores (Dask's processes)
mkdir -p /dev/pts && mount -t devpts devpts /dev/pts
modules=/usr/lib/uml/modules/$(uname -r)/kernel
for m in net/can/can net/can/can-raw drivers/net/can/dev/can-dev drivers/net/can/vcan; do
  insmod "$modules/$m.ko" || echo "uml_init: insmod $m.ko failed"
done
hostname hilsim-guest
if ip link set up lo && ip link add dev vcan0 type vcan && ip link set up vcan0 && cd "$(cat "$job/cwd")"; then
  : > "$job/started"  # the harness's sign that UML booted here
  bash "$job/job.sh" > "$job/output" 2>&1
  echo $? > "$job/rc"
else
  echo "uml_init: the guest's set-up failed before the command"
fi
sync
poweroff -f
