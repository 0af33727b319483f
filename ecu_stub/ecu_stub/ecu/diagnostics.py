"""The ECU's diagnostics, free of I/O like control.py: plausibility checks on
the engine data, the ECU's own internals and what its bus view saw, each
with a debounce, setting diagnostic trouble codes (DTCs) that stay set for
the run (latched, like stored DTCs) and switch the control laws to a
fallback. One call of `Diagnostics.step` is one 10 ms task; every time is
simulated (`dt_s`)."""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from .calibration import Calibration
from .dtcs import CODES, DTC, DTCS, Fallback, signal_name
from .types import EngineData, Fallbacks, Internals

STROKE_DEG = 180.0  # a cylinder's expansion stroke, from its firing TDC
EPS_S = 1e-9        # simulated time is a sum of task periods: equal times may differ by round-off


@dataclass
class Debounce:
    """A condition that must hold at every task for `time_s` to count."""

    time_s: float
    since_s: float | None = None

    def holds(self, condition: bool, t_s: float) -> bool:
        if not condition:
            self.since_s = None
            return False
        if self.since_s is None:
            self.since_s = t_s
        return t_s - self.since_s >= self.time_s - EPS_S


@dataclass(frozen=True)
class BusChecks:
    """What the ECU's bus view saw since its last task."""

    silent_s: Mapping[str, float] = field(default_factory=dict)  # engine frame -> simulated s since its last valid one
    faults: int = 0  # engine frames with a bad checksum, a wrong length or a counter that did not step by one
    crank: Sequence[tuple[float, float]] = ()  # (CrankAngle deg, TorqueBrakeInst N m), one pair per tick


@dataclass(frozen=True)
class _CrankSample:
    t_s: float
    cylinder: int   # 0-based, the one in its expansion stroke
    phase_bin: int
    torque_Nm: float


class Diagnostics:
    """The checks of one ECU. `step` returns the codes set (or, for MISFIRE, extended to
    another cylinder) at that task; `first_set_s` keeps when each code was set."""

    def __init__(self, cal: Calibration, frame_cycles_s: Mapping[str, float]) -> None:
        self.cal, self.d = cal, cal.diagnostics
        self.frame_cycles_s = dict(frame_cycles_s)  # the engine frames watched, with their cycles
        self.t_s = 0.0      # the simulated time of the latest task (the first's may be set before it)
        self.tasks = 0
        self.first_set_s: dict[str, float] = {}
        self.misfire_cylinders = 0
        self.map_model_kPa: float | None = None  # speed density from the ECU's air estimate, the latest
        d = self.d
        # The codes debounced in time (the frame checks count cycles and errors, misfire per cylinder).
        self.debounce = {dtc.code: Debounce(getattr(d, dtc.debounce_s)) for dtc in DTCS if dtc.debounce_s}
        self.overboost = Debounce(d.boost_overboost_s)
        self.misfire_debounce = [Debounce(d.misfire_s) for _ in range(cal.cylinders)]
        self.fault_times: deque[float] = deque()
        self.crank: deque[_CrankSample] = deque()

    def step(self, engine: EngineData | None, internals: Internals, bus: BusChecks, dt_s: float) -> list[str]:
        """One task: `engine` None while the ECU is in its safe state (stale data: only the bus
        checks run), `internals` the ECU's of its previous task."""
        if self.tasks:
            self.t_s += dt_s
        self.tasks += 1
        t = self.t_s
        held = {"ENGINE_FRAME_LOST": self._frame_lost(bus, dt_s), "ENGINE_FRAME_CORRUPT": self._corrupt(bus.faults)}
        conditions = self._engine_conditions(engine, internals) if engine is not None else {}
        for code, debounce in self.debounce.items():
            held[code] = debounce.holds(conditions.get(code, False), t)
        held["BOOST_DEVIATION"] |= self.overboost.holds(conditions.get("overboost", False), t)
        before = self.misfire_cylinders
        self._misfire(bus.crank, engine is not None and internals.fuel_desired_mg > 0)
        held["MISFIRE"] = self.misfire_cylinders != 0
        new = [c for c in CODES if held[c] and c not in self.first_set_s]
        for code in new:
            self.first_set_s[code] = t
        if self.misfire_cylinders != before and "MISFIRE" not in new:
            new.append("MISFIRE")  # another cylinder
        return new

    def _frame_lost(self, bus: BusChecks, dt_s: float) -> bool:
        # Half a task less: in real time the task samples a frame's age with up to a task of phase.
        return any(bus.silent_s.get(name, 0.0) > self.d.frame_lost_cycles * cycle_s - dt_s / 2
                   for name, cycle_s in self.frame_cycles_s.items())

    def _corrupt(self, faults: int) -> bool:
        self.fault_times.extend([self.t_s] * faults)
        while self.fault_times and self.t_s - self.fault_times[0] >= self.d.corrupt_window_s - EPS_S:
            self.fault_times.popleft()
        return len(self.fault_times) >= self.d.corrupt_errors

    def _engine_conditions(self, e: EngineData, i: Internals) -> dict[str, bool]:
        c, d = self.cal, self.d
        model = None
        if i.air_mg > 0:
            # Speed density backwards: p = m R T / (eta_v V_d / n_cyl), m the air per cylinder and
            # cycle (the MAF less what fills the boost volume: the air the fuel is metered for).
            T_K = e.intake_temp_degC + 273.15
            model = self.map_model_kPa = (i.air_mg * 1e-6 * c.cylinders * c.R_air * T_K
                                          / (d.volumetric_efficiency * d.displacement_m3) * 1e-3)
        held = {dtc.code: dtc.condition(e, i, d, model) for dtc in DTCS if dtc.condition is not None}
        held["overboost"] = i.boost_target_kPa > 0 and e.boost_kPa - i.boost_target_kPa > d.boost_overboost_kPa
        return held

    def _misfire(self, crank: Sequence[tuple[float, float]], enabled: bool) -> None:
        """Each cylinder's mean instantaneous torque over its expansion strokes in the window, against
        the other cylinders'. The 10 ms samples alias with the firing (at 2500 rpm the crank advances
        150 deg a sample: a cylinder's samples fall at only 6 angles of its stroke), so the mean is
        taken per phase bin, over the bins every cylinder has samples in: each cylinder is then
        judged over the same part of its stroke, whatever the speed."""
        d, n = self.d, self.cal.cylinders
        for angle_deg, torque_Nm in crank:
            for cyl, tdc in enumerate(d.firing_tdc_deg):
                phase = (angle_deg - tdc) % 720.0
                if phase < STROKE_DEG:
                    phase_bin = int(phase / STROKE_DEG * d.misfire_phase_bins)
                    self.crank.append(_CrankSample(self.t_s, cyl, phase_bin, torque_Nm))
                    break
        while self.crank and self.t_s - self.crank[0].t_s >= d.misfire_window_s - EPS_S:
            self.crank.popleft()
        sums = [[0.0] * d.misfire_phase_bins for _ in range(n)]
        counts = [[0] * d.misfire_phase_bins for _ in range(n)]
        for s in self.crank:
            sums[s.cylinder][s.phase_bin] += s.torque_Nm
            counts[s.cylinder][s.phase_bin] += 1
        shared = [b for b in range(d.misfire_phase_bins) if all(counts[c][b] for c in range(n))]
        judged = enabled and len(shared) >= d.misfire_min_phase_bins
        means = [sum(sums[c][b] / counts[c][b] for b in shared) / max(len(shared), 1) for c in range(n)]
        for c in range(n):
            # Against the cylinders not found misfiring already (one cut off drags the mean down).
            others = [means[o] for o in range(n) if o != c and not self.misfire_cylinders >> o & 1]
            ref = sum(others) / len(others) if others else 0.0
            below = judged and ref > d.misfire_min_torque_Nm and ref - means[c] > d.misfire_max_deficit * ref
            if self.misfire_debounce[c].holds(below, self.t_s):
                self.misfire_cylinders |= 1 << c

    @property
    def fallbacks(self) -> Fallbacks:
        on = {DTC[code].fallback for code in self.first_set_s}
        return Fallbacks(
            open_loop_fuel=Fallback.OPEN_LOOP_FUEL in on,
            # The latest model value; none yet (no air estimate): the sensor's.
            map_substitute_kPa=self.map_model_kPa if Fallback.MAP_MODEL in on else None,
            fuel_cut_cylinders=self.misfire_cylinders,
            boost_limp_home=Fallback.BOOST_LIMP_HOME in on)

    def fallback_text(self, code: str) -> str:
        """The ECU log's words for the fallback `code` switched on."""
        dtc = DTC[code]
        return dtc.log_text(self.cal, self.misfire_cylinders) if dtc.log_text else dtc.fallback.value

    def frame_values(self) -> dict[str, float]:
        """ECU_Diag's payload."""
        return {**{signal_name(c): float(c in self.first_set_s) for c in CODES},
                "MisfireCylinders": float(self.misfire_cylinders), "DtcCount": float(len(self.first_set_s))}
