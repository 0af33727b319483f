"""Simulated time as the bus tells it: the scenario's clock while it runs, and the replay of a
recorded bus (files/bus_files) after it."""

from __future__ import annotations

from .frames import FrameCodec
from .lockstep import TICK_FRAME


class SimClock:
    """Simulated time as the engine frames tell it, not the wall clock: the
    frames are phase-locked to the simulator's steps, so the n-th ENG_Speed
    frame is at (n - 1) cycles, and each ENG_Status frame gives the time
    itself. A simulator that falls behind real time slows this clock too."""

    def __init__(self, codec: FrameCodec, cycle_s: float = 0.010) -> None:
        self.speed_id = codec.db.get_message_by_name("ENG_Speed").frame_id
        self.status = codec.db.get_message_by_name("ENG_Status")
        self.tick = codec.db.get_message_by_name(TICK_FRAME)
        self.cycle_s = cycle_s
        self.t_s = 0.0
        self._status_t: float | None = None
        self._speed_frames = 0
        self._speed_frames_at_status = 0

    @property
    def started(self) -> bool:
        return self._speed_frames > 0

    def raw_frame(self, frame_id: int, data: bytes) -> None:
        if frame_id == self.tick.frame_id and len(data) == self.tick.length:
            # Each tick says its time (a simulator bound without it is counted by ENG_Speed below).
            self.t_s = float(self.tick.decode(data)["SimTime"])
            return
        if frame_id == self.speed_id:
            self._speed_frames += 1
        elif frame_id == self.status.frame_id and len(data) == self.status.length:
            # Sent at the same step as an ENG_Speed frame, after it.
            self._status_t = float(self.status.decode(data)["SimTime"])
            self._speed_frames_at_status = self._speed_frames
        else:
            return
        if self._status_t is None:
            self.t_s = (self._speed_frames - 1) * self.cycle_s
        else:
            self.t_s = self._status_t + (self._speed_frames - self._speed_frames_at_status) * self.cycle_s
