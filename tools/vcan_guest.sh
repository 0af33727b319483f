#!/usr/bin/env bash
# Runs a command inside a throw-away qemu (TCG) guest that has a real
# SocketCAN vcan0, for hosts whose kernel has no SocketCAN.
#
#   tools/vcan_guest.sh [--timeout SECONDS] -- COMMAND [ARG...]
#
# The guest boots the host's Debian kernel with a tiny initramfs (busybox
# and the virtio, 9p and CAN modules), mounts the host's root file system
# over virtio-9p and chroots into it, so COMMAND runs on the same files at
# the same paths, in the current directory, as root. vcan0 (and the loopback,
# for Dask on localhost) is up before it
# starts. Prints COMMAND's output, exits with its exit code; 125 when the
# guest could not run it (the console log is printed then). KVM hangs at
# boot on these machines: always TCG, so timing inside says nothing.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
timeout_s=120
while [[ $# -gt 0 ]]; do
  case "$1" in
    --timeout) timeout_s="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "vcan_guest: unknown option '$1'; usage: $0 [--timeout S] -- COMMAND [ARG...]" >&2; exit 125 ;;
  esac
done
if [[ $# -eq 0 ]]; then
  echo "vcan_guest: no command; usage: $0 [--timeout S] -- COMMAND [ARG...]" >&2
  exit 125
fi

kver="${HILSIM_GUEST_KERNEL:-$(ls /boot/vmlinuz-* 2>/dev/null | sed 's|/boot/vmlinuz-||' | sort -V | tail -1)}"
kernel="/boot/vmlinuz-$kver"
modules_dir="/lib/modules/$kver/kernel"
for need in "$kernel" "$modules_dir" /bin/busybox "$(command -v qemu-system-x86_64 || echo /nonexistent)"; do
  if [[ ! -e "$need" ]]; then
    echo "vcan_guest: '$need' is missing: run tools/setup.sh (linux-image-amd64, busybox-static, qemu-system-x86)" >&2
    exit 125
  fi
done

# The initramfs, built once per kernel (and again when this script changes).
cache="$ROOT/build/guest"
initrd="$cache/initramfs-$kver.cpio.gz"
if [[ ! -f "$initrd" || "$initrd" -ot "${BASH_SOURCE[0]}" ]]; then
  mkdir -p "$cache"
  staging="$(mktemp -d)"
  trap 'rm -rf "$staging"' EXIT
  mkdir -p "$staging"/{bin,modules,proc,sys,dev,mnt}
  cp /bin/busybox "$staging/bin/busybox"
  ln -s busybox "$staging/bin/sh"
  # Dependency order (docs: test-environment.md).
  order="virtio_ring virtio virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci netfs fscache 9pnet
         9pnet_virtio 9p can can-raw can-dev vcan"
  for m in $order; do
    f="$(find "$modules_dir" -name "$m.ko" | head -1)"
    if [[ -z "$f" ]]; then echo "vcan_guest: module $m.ko not found under $modules_dir" >&2; exit 125; fi
    cp "$f" "$staging/modules/"
  done
  echo $order > "$staging/modules/order"
  cat > "$staging/init" <<'INIT'
#!/bin/busybox sh
bb=/bin/busybox
$bb mount -t proc proc /proc
$bb mount -t sysfs sys /sys
$bb mount -t devtmpfs dev /dev
for m in $($bb cat /modules/order); do $bb insmod /modules/$m.ko || echo "vcan_guest: insmod $m failed"; done
job=$($bb sed -n 's/.*hilsim_job=\([^ ]*\).*/\1/p' /proc/cmdline)
if $bb mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 hostroot /mnt; then
  $bb mount --bind /proc /mnt/proc
  $bb mount --bind /sys /mnt/sys
  $bb mount --bind /dev /mnt/dev
  $bb mkdir -p /mnt/dev/shm && $bb mount -t tmpfs -o mode=1777 shm /mnt/dev/shm  # POSIX semaphores (Dask's processes)
  $bb chroot /mnt /bin/sh -c "ip link set up lo && ip link add dev vcan0 type vcan && ip link set up vcan0 && cd \"\$(cat $job/cwd)\" && bash $job/job.sh > $job/output 2>&1; echo \$? > $job/rc"
else
  echo "vcan_guest: mounting the host file system failed"
fi
$bb sync
echo o > /proc/sysrq-trigger
INIT
  chmod +x "$staging/init"
  (cd "$staging" && find . | cpio -o -H newc --quiet | gzip -1) > "$initrd.$$"
  mv "$initrd.$$" "$initrd"  # atomic: a harness running beside this one sees old or new, never half
  rm -rf "$staging"
  trap - EXIT
fi

job="$(mktemp -d /tmp/vcan_guest.XXXXXX)"
trap 'rm -rf "$job"' EXIT
pwd > "$job/cwd"
# bash quoting (printf %q); the guest runs the job with bash.
printf "%q " "$@" > "$job/job.sh"
echo >> "$job/job.sh"

set +e
timeout "$timeout_s" qemu-system-x86_64 -accel tcg -cpu Nehalem -m 1024 -smp 2 -nographic -no-reboot -nic none \
  -kernel "$kernel" -initrd "$initrd" -append "console=ttyS0 quiet panic=-1 hilsim_job=$job" \
  -fsdev "local,id=hostroot,path=/,security_model=passthrough" \
  -device "virtio-9p-pci,fsdev=hostroot,mount_tag=hostroot" > "$job/console.log" 2>&1
qemu_rc=$?
set -e

if [[ ! -f "$job/rc" ]]; then
  if [[ $qemu_rc -eq 124 ]]; then echo "vcan_guest: the guest did not finish within ${timeout_s} s" >&2; fi
  echo "vcan_guest: the guest could not run the command (qemu exit $qemu_rc); its console:" >&2
  tail -n 40 "$job/console.log" >&2
  exit 125
fi
cat "$job/output"
exit "$(cat "$job/rc")"
