"""What a node sees of the bus: the latest value of every signal, each frame checked (length,
checksum, counter)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import can

from .frames import Decoded, FrameCodec


def is_data_frame(msg: can.Message) -> bool:
    return not (msg.is_error_frame or msg.is_remote_frame)


@dataclass
class BusView:
    """The latest value of every signal seen on the bus, checked."""

    codec: FrameCodec
    values: dict[str, float] = field(default_factory=dict)
    frames: dict[str, int] = field(default_factory=dict)     # valid frames per frame name
    faults: dict[str, int] = field(default_factory=dict)     # wrong length, bad checksum or counter not +1
    counters: dict[str, int] = field(default_factory=dict)   # the last valid frame's, none after a fault
    last_seen: dict[str, float] = field(default_factory=dict)  # monotonic time of each frame's last valid one
    unknown: int = 0

    def take(self, frame_id: int, data: bytes, now: float) -> Decoded | None:
        """Decodes one data frame; returns it, or None if it is not usable (its values are not taken)."""
        try:
            message = self.codec.db.get_message_by_frame_id(frame_id)
        except KeyError:
            self.unknown += 1
            return None
        if len(data) != message.length:
            self.fault(message.name)
            return None
        d = self.codec.decode(frame_id, data)
        if not d.checksum_ok:
            self.fault(d.name)
            return None
        last = self.counters.get(d.name)
        self.counters[d.name] = d.counter
        if last is not None and d.counter != (last + 1) & 0x0F:
            # Frames lost or repeated in between: counted; this one checks out and is used.
            self.faults[d.name] = self.faults.get(d.name, 0) + 1
        self.values.update(d.values)
        self.frames[d.name] = self.frames.get(d.name, 0) + 1
        self.last_seen[d.name] = now
        return d

    def fault(self, name: str) -> None:
        self.faults[name] = self.faults.get(name, 0) + 1
        # As the simulator does: any counter after a bad frame, so that one fault counts once.
        self.counters.pop(name, None)

    def drain(self, bus: can.BusABC) -> list[Decoded]:
        """Takes every queued frame; returns those it used, in order."""
        used = []
        while (msg := bus.recv(timeout=0)) is not None:
            if is_data_frame(msg) and (d := self.take(msg.arbitration_id, bytes(msg.data), time.monotonic())):
                used.append(d)
        return used
