#!/usr/bin/env python3
"""Does vcan keep a sender's frames in order? The question behind lock-step's
"a tick's frames arrive before its HIL_Tick". A sender at SCHED_FIFO 69 (as
hilsim's CAN I/O thread) sends numbered frames in bursts of seven while on
every CPU a SCHED_FIFO 70 neighbour (as the lock-step workers of a run beside
it) computes 1 ms and sleeps 1 ms; two raw sockets read the frames between
bursts. Counted per socket: how often a frame arrived after a later one, with
the sender pinned to one CPU and free to move. Needs SocketCAN (vcan0 up) and
permission for SCHED_FIFO, and two CPUs in one kernel (the question is what
happens across them): run it in the qemu guest, not User-Mode Linux (one CPU),

    tools/vcan_guest.sh --guest qemu --timeout 900 -- python3 bench/vcan_frame_order.py [--frames 20000] [--rounds 2]
"""

from __future__ import annotations

import argparse
import os
import platform
import socket
import struct
import sys
import time

CAN_FRAME = "=IB3x8s"  # struct can_frame
BURST = 7  # a tick's frames


def open_socket(channel: str) -> socket.socket:
    s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    s.bind((channel,))
    return s


def neighbour(cpu: int) -> int:
    """A busy real-time process on `cpu`, 1 ms on and 1 ms off; its pid."""
    pid = os.fork()
    if pid == 0:
        try:
            os.sched_setaffinity(0, {cpu})
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(70))
            while True:
                start = time.monotonic()
                while time.monotonic() - start < 0.001:
                    pass
                time.sleep(0.001)
        finally:
            os._exit(1)  # never back into the parent's code
    return pid


def count_out_of_order(channel: str, frames: int, cpus: list[int], pinned: bool) -> list[tuple[int, int]]:
    """Per socket: (frames received, times a frame came after a later one)."""
    readers = [open_socket(channel) for _ in range(2)]
    for r in readers:
        r.setblocking(False)
    sender = open_socket(channel)
    seen: list[list[int]] = [[], []]

    def drain() -> None:
        for r, numbers in zip(readers, seen):
            while True:
                try:
                    numbers.append(struct.unpack_from("=I", r.recv(16), 8)[0])
                except BlockingIOError:
                    break

    neighbours = [neighbour(cpu) for cpu in cpus]
    try:
        os.sched_setaffinity(0, cpus[:1] if pinned else cpus)
        for n in range(frames):
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(69))
            sender.send(struct.pack(CAN_FRAME, 0x100, 8, struct.pack("=Q", n)))
            if n % BURST == BURST - 1:
                os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))  # the readers are not real-time
                drain()
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        time.sleep(0.5)
        drain()
    finally:
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        os.sched_setaffinity(0, cpus)
        for pid in neighbours:
            os.kill(pid, 9)
            os.waitpid(pid, 0)
        for s in readers + [sender]:
            s.close()
    return [(len(numbers), sum(1 for a, b in zip(numbers, numbers[1:]) if b < a)) for numbers in seen]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--channel", default="vcan0")
    p.add_argument("--frames", type=int, default=20000)
    p.add_argument("--rounds", type=int, default=2)
    args = p.parse_args(argv)
    try:
        open_socket(args.channel).close()
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    except OSError as e:
        raise SystemExit(f"vcan_frame_order: needs SocketCAN with {args.channel} up and SCHED_FIFO ({e}); run it "
                         "in the guest: tools/vcan_guest.sh --guest qemu -- python3 bench/vcan_frame_order.py") from None
    cpus = sorted(os.sched_getaffinity(0))
    print(f"Machine: {platform.node()}: {os.cpu_count()} CPUs, {platform.release()}")
    print(f"{args.frames} frames in bursts of {BURST}, real-time neighbours on CPUs {cpus}")
    print("\n| sender | round | socket | frames received | out of order |")
    print("|---|---|---|---|---|")
    for round_no in range(1, args.rounds + 1):
        for pinned in (True, False):
            for i, (got, late) in enumerate(count_out_of_order(args.channel, args.frames, cpus, pinned)):
                print(f"| {'pinned' if pinned else 'free to move'} | {round_no} | {i} | {got} | {late} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
