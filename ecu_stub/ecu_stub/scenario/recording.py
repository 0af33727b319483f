"""A scenario run's recording: the decoded bus at each bench tick with the stub ECU's internals
beside it, and the units of its columns."""

from __future__ import annotations

from ..bus.frames import FrameCodec
from ..bus.recording import Recording
from ..bus.view import BusView
from ..ecu.node import EcuNode


# The stub ECU's variables recorded beside the bus, with their units.
INTERNALS = {"ecu.boost_target": "kPa", "ecu.air": "mg", "ecu.fuel_desired": "mg", "ecu.lambda_trim": "1",
             "ecu.film": "mg", "ecu.safe_state": "1", "ecu.map_model": "kPa"}


def internal_values(ecu: EcuNode) -> list[float]:
    """The ECU's INTERNALS now, in that order."""
    i, model = ecu.ecu.internals, ecu.diagnostics.map_model_kPa
    return [i.boost_target_kPa, i.air_mg, i.fuel_desired_mg, i.lambda_trim, i.film_mg, float(ecu.state == "safe"),
            model if model is not None else float("nan")]


def decode_recording(codec: FrameCodec, raw: list[tuple[int, bytes]], ticks: list[tuple[float, int, list[float]]]) -> Recording:
    """One row per bench tick: the latest decoded value of every signal, then the ECU's internals."""
    view = BusView(codec)
    signals = [n for m in codec.db.messages for n in codec.payload_signals(m.name)]
    rec = Recording(["t", *signals, *INTERNALS])
    done = 0
    for t, upto, internals in ticks:
        for frame_id, data in raw[done:upto]:
            view.take(frame_id, data, 0.0)
        done = upto
        rec.rows.append([t, *(view.values.get(c, float("nan")) for c in signals), *internals])
    return rec


def units(codec: FrameCodec) -> dict[str, str]:
    u = {s.name: s.unit or "1" for m in codec.db.messages for s in m.signals}
    return {**u, "t": "s", **INTERNALS}
