"""The scenario file: the bench's profiles over simulated time (pedal, dynamometer speed and
load, sent as the DBC's BENCH frames), the simulator config, the ECU calibration, an optional
saved state and faults, and the assertions (assertions.py)."""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from pathlib import Path

from ..bus.frames import FrameCodec
from ..common.yaml_file import Node, beside, load
from .assertions import Assertion, parse_assertion


@dataclass(frozen=True)
class Profile:
    """Value over simulated time through (t, value) points, linear between
    them; two points at one time make a step."""

    t: tuple[float, ...]
    v: tuple[float, ...]

    def __call__(self, t_s: float) -> float:
        i = bisect.bisect_right(self.t, t_s)
        if i == 0:
            return self.v[0]
        if i == len(self.t):
            return self.v[-1]
        t0, t1, v0, v1 = self.t[i - 1], self.t[i], self.v[i - 1], self.v[i]
        return v1 if t1 == t0 else v0 + (v1 - v0) * (t_s - t0) / (t1 - t0)


def _profile(node: Node, key: str) -> Profile:
    points = node.get(key)
    if (not isinstance(points, list) or not points
            or not all(isinstance(p, list) and len(p) == 2 and all(isinstance(x, (int, float)) for x in p) for p in points)):
        raise node.fail(key, "expected a list of [time_s, value] points")
    t = tuple(float(p[0]) for p in points)
    if any(b < a for a, b in zip(t, t[1:])):
        raise node.fail(key, "the times must not decrease")
    return Profile(t, tuple(float(p[1]) for p in points))


@dataclass(frozen=True)
class Scenario:
    file: Path
    name: str
    simulator_config: Path
    calibration: Path
    duration_s: float
    pedal: Profile
    speed: Profile
    load_torque: Profile
    assertions: list[Assertion]
    initial_state: Path | None = None  # a saved, settled engine (`hilsim run --save-state`)
    has_faults: bool = False  # a `faults:` list, which the simulator reads and checks (can.faults_file)

    @staticmethod
    def load(path: str | Path, codec: FrameCodec) -> Scenario:
        n = load(path)
        n.check_keys({"name", "simulator", "ecu", "initial_state", "duration_s", "profiles", "faults", "assertions"})
        prof = n.section("profiles")
        prof.check_keys({"pedal_pct", "speed_rpm", "load_Nm"})
        # Any signal on the bus: the engine's, and the ECU's own commands and codes (its reaction).
        bus_signals = {s for m in codec.db.messages for s in codec.payload_signals(m.name)}
        items = n.get("assertions")
        if not isinstance(items, list) or not all(isinstance(a, Node) for a in items):
            raise n.fail("assertions", "expected a list of assertions (maps)")
        simulator = beside(n.file, n.string("simulator"))
        if not simulator.exists():
            raise n.fail("simulator", f"no simulator config '{simulator}'")
        calibration = beside(n.file, n.string("ecu"))
        if not calibration.is_file():
            raise n.fail("ecu", f"no ECU calibration '{calibration}'")
        state = beside(n.file, n.string("initial_state")) if n.get("initial_state", None) is not None else None
        if state is not None and not state.exists():
            raise n.fail("initial_state", f"no state file '{state}' (tools/make_states.sh writes the shipped ones)")
        return Scenario(Path(path), n.string("name"), simulator, calibration,
                        n.number("duration_s", lo=0.01, hi=1e5), _profile(prof, "pedal_pct"),
                        _profile(prof, "speed_rpm"), _profile(prof, "load_Nm"),
                        [parse_assertion(a, bus_signals) for a in items], state, n.get("faults", None) is not None)
