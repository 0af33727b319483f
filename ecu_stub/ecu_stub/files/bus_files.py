"""The bus of a closed-loop run in Vector's formats: bus.blf (binary logging)
and bus.asc (its text twin), written by python-can's writers from every data
frame the scenario's recorder received (engine, ECU, bench and tick frames, as
they were on the bus, with the kernel's receive timestamps)."""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from pathlib import Path

import can
import numpy as np

from ..bus.frames import FrameCodec
from ..common.run_folder import write_whole
from ..bus.sim_clock import SimClock

BLF, ASC = "bus.blf", "bus.asc"


def _log(writer: type[can.io.generic.MessageWriter], frames: Sequence[can.Message], path: Path) -> None:
    with writer(path) as w:
        for m in frames:
            w.on_message_received(m)


def write_bus_files(frames: Sequence[can.Message], out: Path) -> list[Path]:
    return [write_whole(out / name, partial(_log, writer, frames)) for name, writer in ((BLF, can.BLFWriter),
                                                                                      (ASC, can.ASCWriter))]


def read_bus(folder: Path) -> list[can.Message] | None:
    """The frames of `folder`/bus.blf; None when the folder has none (not a closed-loop run)."""
    path = folder / BLF
    if not path.is_file():
        return None
    with can.BLFReader(path) as reader:
        return list(reader)


def simulated_times(codec: FrameCodec, frames: Sequence[can.Message]) -> np.ndarray:
    """The simulated time [s] at each frame, as the scenario's clock read it
    from the frames themselves (the engine's and the tick's): the same replay
    gives the same times after the run."""
    clock = SimClock(codec)
    t_s = np.empty(len(frames))
    for i, m in enumerate(frames):
        clock.raw_frame(m.arbitration_id, bytes(m.data))
        t_s[i] = clock.t_s
    # The tick's time and the one counted on from ENG_Status can differ in the
    # last bit; a time base must not run backwards.
    return np.maximum.accumulate(t_s)
