#!/usr/bin/env bash
# Runs a command inside a throw-away Linux guest that has a real SocketCAN
# vcan0, for hosts whose kernel has no SocketCAN (these machines' has none).
#
#   tools/vcan_guest.sh [--timeout SECONDS] [--guest auto|uml|qemu] -- COMMAND [ARG...]
#
# The guest mounts the host's root file system, so COMMAND runs on the same
# files at the same paths, in the current directory, as root, with lo and
# vcan0 up and /dev/shm mounted (Dask's semaphores). Prints COMMAND's output
# and exits with its exit code; 125 when the guest could not run it (its
# console is printed then). A line on stderr says which guest ran it, and
# the command sees it as HILSIM_IN_GUEST (uml or qemu).
#
# Two guests, the first that boots here (--guest, or HILSIM_GUEST, picks one):
# - uml: User-Mode Linux (Debian's user-mode-linux, /usr/bin/linux.uml), a
#   Linux kernel that is an ordinary process of the host. The guest's code
#   runs on the host's CPU unemulated (Python 1.7x the host's time); only
#   system calls and page faults go through the UML kernel, and they are
#   slow there (clock_gettime ~20 us against 32 ns). It boots in about 2 s
#   with the host's root over hostfs and loads can, can-raw, can-dev and
#   vcan from the package's modules (tools/uml_init.sh is its init). One
#   CPU: the tests run one-CPU layouts in it.
# - qemu: the host's Debian kernel under qemu TCG (KVM hangs at boot on
#   these machines) with a tiny initramfs that mounts the host's root over
#   virtio-9p: 2 CPUs, but every instruction emulated (Python 28x slower).
#   The fallback where UML cannot boot (it crashed at start on an earlier,
#   Intel machine of this kind); auto probes UML once per UML build and CPU
#   model and remembers a failure in build/guest/uml-probe-*.
# HILSIM_GUEST_MEM_MB sizes UML's memory (2048 MB, taken from /dev/shm as it
# is touched); qemu's is 1024 MB.
# Timing inside either guest says nothing about real time: deadlines there
# are reported, never judged.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage="usage: $0 [--timeout S] [--guest auto|uml|qemu] -- COMMAND [ARG...]"
timeout_s=120
guest="${HILSIM_GUEST:-auto}"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --timeout) timeout_s="$2"; shift 2 ;;
    --guest) guest="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "vcan_guest: unknown option '$1'; $usage" >&2; exit 125 ;;
  esac
done
if [[ $# -eq 0 ]]; then
  echo "vcan_guest: no command; $usage" >&2
  exit 125
fi
case "$guest" in
  auto|uml|qemu) ;;
  *) echo "vcan_guest: unknown guest '$guest' (from --guest or HILSIM_GUEST): expected auto, uml or qemu" >&2; exit 125 ;;
esac
cache="$ROOT/build/guest"
mkdir -p "$cache" || { echo "vcan_guest: cannot create $cache" >&2; exit 125; }
job="$(mktemp -d /tmp/vcan_guest.XXXXXX)" || { echo "vcan_guest: cannot create a job folder in /tmp" >&2; exit 125; }
# A harness that is stopped takes its guest with it (timeout runs it in a
# process group of its own).
guest_pid=
trap 'rm -rf "$job"' EXIT
trap '[[ -n $guest_pid ]] && kill -TERM -- "-$guest_pid" 2>/dev/null; exit 125' INT TERM HUP
pwd > "$job/cwd"
# bash quoting (printf %q); the guest runs the job with bash.
printf "%q " "$@" > "$job/job.sh"
echo >> "$job/job.sh"

# Each runner: 0 when the command ran to its end ($job/rc written), 1 when
# the guest ended by itself before it reached the command (it cannot boot
# here), 2 when it timed out or started the command but did not finish it.
uml="${HILSIM_GUEST_UML:-/usr/bin/linux.uml}"  # another UML kernel (the tests' stand-in for one that cannot boot)
run_uml() {
  if [[ ! -x "$uml" ]]; then
    echo "vcan_guest: $uml is missing: run tools/setup.sh (user-mode-linux)" > "$job/console.log"
    return 1
  fi
  # Its memory is a file mapped by the UML process: on tmpfs, not the disk.
  local tmp=/dev/shm
  [[ -w $tmp ]] || tmp=/tmp
  local rc=0
  # The init from the job folder: the kernel's command line takes no path with a space in it.
  cp "$ROOT/tools/uml_init.sh" "$job/init"
  TMPDIR=$tmp timeout -k 10 "$timeout_s" "$uml" mem="${HILSIM_GUEST_MEM_MB:-2048}M" root=/dev/root rootfstype=hostfs \
    rootflags=/ rw init="$job/init" con=null con0=null,fd:1 umid="vcan_guest_$$" uml_dir="$job" \
    hilsim_job="$job" quiet < /dev/null > "$job/console.log" 2>&1 &
  guest_pid=$!
  wait "$guest_pid" || rc=$?
  guest_pid=
  finished "User-Mode Linux" "$rc"
}

# What a runner returns once its guest has ended with exit code RC.
finished() {  # NAME RC
  [[ -f "$job/rc" ]] && return 0
  if [[ $2 -eq 124 || $2 -eq 137 ]]; then
    echo "vcan_guest: the guest did not finish within ${timeout_s} s" >&2
  elif [[ ! -f "$job/started" ]]; then
    return 1
  fi
  echo "vcan_guest: $1 started the command but did not finish it (exit $2); its console:" >&2
  return 2
}

run_qemu() {
  local kver kernel modules_dir need initrd staging order m f rc
  kver="${HILSIM_GUEST_KERNEL:-$(ls /boot/vmlinuz-* 2>/dev/null | sed 's|/boot/vmlinuz-||' | sort -V | tail -1)}"
  kernel="/boot/vmlinuz-$kver"
  modules_dir="/lib/modules/$kver/kernel"
  for need in "$kernel" "$modules_dir" /bin/busybox "$(command -v qemu-system-x86_64 || echo /nonexistent)"; do
    if [[ ! -e "$need" ]]; then
      echo "vcan_guest: '$need' is missing: run tools/setup.sh (linux-image-amd64, busybox-static, qemu-system-x86)" \
        > "$job/console.log"
      return 1
    fi
  done
  # The initramfs, built once per kernel (and again when this script changes).
  initrd="$cache/initramfs-$kver.cpio.gz"
  if [[ ! -f "$initrd" || "$initrd" -ot "${BASH_SOURCE[0]}" ]]; then
    staging="$job/initramfs"
    mkdir -p "$staging"/{bin,modules,proc,sys,dev,mnt}
    cp /bin/busybox "$staging/bin/busybox"
    ln -s busybox "$staging/bin/sh"
    # Dependency order (docs: test-environment.md).
    order="virtio_ring virtio virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci netfs fscache 9pnet
           9pnet_virtio 9p can can-raw can-dev vcan"
    for m in $order; do
      f="$(find "$modules_dir" -name "$m.ko" | head -1)"
      if [[ -z "$f" ]]; then echo "vcan_guest: module $m.ko not found under $modules_dir" > "$job/console.log"; return 1; fi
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
  $bb chroot /mnt /bin/sh -c "ip link set up lo && ip link add dev vcan0 type vcan && ip link set up vcan0 && cd \"\$(cat $job/cwd)\" && : > $job/started && HILSIM_IN_GUEST=qemu bash $job/job.sh > $job/output 2>&1; echo \$? > $job/rc"
else
  echo "vcan_guest: mounting the host file system failed"
fi
$bb sync
echo o > /proc/sysrq-trigger
INIT
    chmod +x "$staging/init"
    if ! (set -o pipefail; cd "$staging" && find . | cpio -o -H newc --quiet | gzip -1) > "$initrd.$$"; then
      echo "vcan_guest: building the initramfs failed" > "$job/console.log"
      rm -f "$initrd.$$"
      return 1
    fi
    mv "$initrd.$$" "$initrd"  # atomic: a harness running beside this one sees old or new, never half
  fi
  rc=0
  timeout -k 10 "$timeout_s" qemu-system-x86_64 -accel tcg -cpu Nehalem -m 1024 -smp 2 -nographic -no-reboot -nic none \
    -kernel "$kernel" -initrd "$initrd" -append "console=ttyS0 quiet panic=-1 hilsim_job=$job" \
    -fsdev "local,id=hostroot,path=/,security_model=passthrough" \
    -device "virtio-9p-pci,fsdev=hostroot,mount_tag=hostroot" > "$job/console.log" 2>&1 &
  guest_pid=$!
  wait "$guest_pid" || rc=$?
  guest_pid=
  finished "the qemu guest" "$rc"
}

# auto: UML unless it failed to boot here before (probed once per UML build and CPU model).
probe_key="$(stat -L -c '%n %s %Y' "$uml" 2>/dev/null || echo "$uml missing") $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 || true)"
probe="$cache/uml-probe-$(echo "$probe_key" | sha256sum | cut -c1-12)"
if [[ $guest == auto ]]; then
  guest=uml
  if [[ -f $probe && "$(head -1 "$probe")" == "failed $probe_key" ]]; then
    echo "vcan_guest: User-Mode Linux did not boot on this machine ($probe); using qemu TCG" >&2
    guest=qemu
  fi
  fallback=qemu
else
  fallback=
fi

status=0
if [[ $guest == uml ]]; then
  run_uml || status=$?
  # Only auto remembers, and only a UML that ended by itself before the command: not a timeout.
  if [[ $status -eq 1 && -n $fallback ]]; then
    { echo "failed $probe_key"; tail -n 40 "$job/console.log"; } > "$probe.$$" && mv "$probe.$$" "$probe"
    echo "vcan_guest: User-Mode Linux could not boot here; its console:" >&2
    tail -n 20 "$job/console.log" >&2
    echo "vcan_guest: falling back to qemu TCG (remembered in $probe)" >&2
    guest=qemu status=0
  elif [[ $status -eq 0 ]]; then
    rm -f "$probe"  # it boots here (again)
  fi
fi
if [[ $guest == qemu ]]; then
  run_qemu || status=$?
fi

case $status in
  0)
    if [[ ! "$(cat "$job/rc")" =~ ^[0-9]+$ ]]; then
      echo "vcan_guest: the guest left no exit code for the command; its console:" >&2
      tail -n 40 "$job/console.log" >&2
      exit 125
    fi
    if [[ $guest == uml ]]; then echo "vcan_guest: ran in User-Mode Linux $("$uml" --version 2>/dev/null | head -1 | grep -o '[0-9][0-9.]*$') (1 CPU, native speed)" >&2
    else echo "vcan_guest: ran in qemu TCG (2 CPUs, emulated)" >&2; fi
    cat "$job/output"
    exit "$(cat "$job/rc")" ;;
  1)
    echo "vcan_guest: the $guest guest could not boot:" >&2
    tail -n 40 "$job/console.log" >&2
    exit 125 ;;
  *)
    tail -n 40 "$job/console.log" >&2
    exit 125 ;;
esac
