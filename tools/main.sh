#!/usr/bin/env bash
# The main job: set up, then the closed-loop run: the simulator in real time
# with the engine on vcan0, the stub ECU and the bench (ecu-stub scenario),
# the default scenario's verdict and the deadline summary on screen, the
# report folder in runs/<scenario>/. On a host whose kernel has no SocketCAN
# the same scenario goes inside the guest harness (tools/vcan_guest.sh), in
# lock-step.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
tools/setup.sh
scenario="${1:-configs/scenarios/tip_in_2500rpm.yaml}"
out="runs/$(basename "${scenario%.yaml}")"
run=(.venv/bin/ecu-stub scenario "$scenario" --out "$root/$out")

source tools/socketcan.sh
if has_socketcan; then
  if ! ip link show vcan0 >/dev/null 2>&1; then
    if [[ $(id -u) -eq 0 ]]; then
      modprobe vcan 2>/dev/null || true
      ip link add dev vcan0 type vcan && ip link set up vcan0
    else
      echo "main: no vcan0: 'sudo modprobe vcan && sudo ip link add dev vcan0 type vcan && sudo ip link set up vcan0'" >&2
      exit 3
    fi
  fi
  exec "${run[@]}"
fi

# Inside the guest (User-Mode Linux: one CPU; qemu TCG where UML cannot
# boot) timing says nothing about real time, so there the closed loop runs
# in lock-step: as fast as the guest allows, the bench and the ECU answering
# each CAN tick, the same verdict every time; and the engine runs on the one
# CPU the guest has, one worker holding every partition (its results are
# those of the shipped two-worker layout: tests/cli/test_worker_layout.py).
# `ecu-stub scenario --realtime-factor 0.1 --emulated` inside
# tools/vcan_guest.sh paces it instead.
one_cpu='executive.workers=[{cpu: 0, partitions: [airpath, cyl1, cyl2, cyl3, cyl4]}]'
echo "main: this kernel has no SocketCAN, so the closed loop runs inside a guest with a real vcan0 (tools/vcan_guest.sh)"
echo "main: in lock-step (deterministic, as fast as the guest allows) on the guest's one CPU; deadlines there are reported, not judged"
exec tools/vcan_guest.sh --timeout 1800 -- "${run[@]}" --lockstep --emulated --sim-set "$one_cpu"
