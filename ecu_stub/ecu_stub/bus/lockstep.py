"""Lock-step on the bus: the simulator's HIL_Tick (TickClock) and the frames a process sent until
they are back (SentFrames)."""

from __future__ import annotations

import time
from collections.abc import Callable

import can

from .frames import FrameCodec
from .view import is_data_frame

TICK_FRAME = "HIL_Tick"  # last in each CAN tick; in lock-step the simulator waits for its answer


class TickClock:
    """Lock-step: waits for each HIL_Tick on its own socket and knows its simulated time. vcan
    hands a frame to every socket at once and delivers the frames one CPU sends in the order
    sent; the simulator sends a tick's frames from one CPU (in lock-step it pins its I/O thread),
    so when the tick is here, the tick's other frames are in every other socket's queue too."""

    def __init__(self, bus: can.BusABC, codec: FrameCodec) -> None:
        """`bus`: a bus of its own, which it closes (only the ticks reach it)."""
        self.message = codec.db.get_message_by_name(TICK_FRAME)
        self.bus = bus
        bus.set_filters([{"can_id": self.message.frame_id, "can_mask": 0x7FF, "extended": False}])
        self.t_s = 0.0
        self.ticks = 0

    def wait(self, timeout_s: float) -> bool:
        """True at the next tick (its time in t_s), False after timeout_s without one."""
        msg = self.bus.recv(timeout=timeout_s)
        if msg is None or not is_data_frame(msg) or len(msg.data) != self.message.length:
            return False
        self.t_s = float(self.message.decode(bytes(msg.data))["SimTime"])
        self.ticks += 1
        return True

    def close(self) -> None:
        self.bus.shutdown()


class SentFrames:
    """Lock-step: the frames this process sent, until a socket of its own has them back. vcan
    hands a frame to every socket at once, but only when the CPU it was sent on gets to it: its
    backlog can wait behind a real-time thread (bench/results.md). The ECU reads the bench's
    frames of a tick, and the recorder the ECU's, only once they are there."""

    def __init__(self) -> None:
        self.pending: list[tuple[int, bytes]] = []

    def send(self, bus: can.BusABC, msg: can.Message) -> None:
        bus.send(msg)
        self.pending.append((msg.arbitration_id, bytes(msg.data)))

    def wait(self, bus: can.BusABC, take: Callable[[can.Message], None], timeout_s: float) -> int:
        """Reads `bus` (each frame to `take`) until every frame sent came back or timeout_s (wall)
        passed; returns how many did not, and forgets them."""
        deadline = time.monotonic() + timeout_s
        while self.pending and (left := deadline - time.monotonic()) > 0:
            msg = bus.recv(timeout=left)
            if msg is None:
                break
            take(msg)
            try:
                self.pending.remove((msg.arbitration_id, bytes(msg.data)))
            except ValueError:
                pass  # someone else's frame
        missed = len(self.pending)
        self.pending.clear()
        return missed


def send(bus: can.BusABC, msg: can.Message, sent: SentFrames | None) -> None:
    """Sends; in lock-step through `sent`, which then waits for it to come back."""
    if sent is None:
        bus.send(msg)
    else:
        sent.send(bus, msg)
