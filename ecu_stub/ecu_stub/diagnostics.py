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
from typing import TYPE_CHECKING

from .yaml_file import Node

if TYPE_CHECKING:
    from .control import Calibration, EngineData, Internals

# In ECU_Diag's bit order (bits 0..7); each calibrated under its lower-case name.
CODES = ("LAMBDA_IMPLAUSIBLE", "LAMBDA_STUCK", "MAP_OUT_OF_RANGE", "MAP_IMPLAUSIBLE",
         "ENGINE_FRAME_LOST", "ENGINE_FRAME_CORRUPT", "MISFIRE", "BOOST_DEVIATION")
DIAG_FRAME = "ECU_Diag"
STROKE_DEG = 180.0  # a cylinder's expansion stroke, from its firing TDC
EPS_S = 1e-9        # simulated time is a sum of task periods: equal times may differ by round-off


def signal_name(code: str) -> str:
    """The code's 1-bit ECU_Diag signal: LAMBDA_STUCK -> DtcLambdaStuck."""
    return "Dtc" + "".join(word.capitalize() for word in code.split("_"))


def cylinders_text(mask: int) -> str:
    return ", ".join(str(c + 1) for c in range(mask.bit_length()) if mask >> c & 1)


@dataclass(frozen=True)
class Fallbacks:
    """What the control laws do instead while codes are set."""

    open_loop_fuel: bool = False              # lambda trim held at 0, its PI reset
    map_substitute_kPa: float | None = None   # for the spark and cam maps, in place of the MAP sensor
    fuel_cut_cylinders: int = 0               # bit c-1: no fuel to cylinder c
    boost_limp_home: bool = False             # no boost target, the wastegate open


def _interval(node: Node, key: str, lo: float, hi: float) -> tuple[float, float]:
    v = node.numbers(key)
    if len(v) != 2 or not lo <= v[0] < v[1] <= hi:
        raise node.fail(key, f"expected [low, high] with {lo:g} <= low < high <= {hi:g}, got {v}")
    return v[0], v[1]


@dataclass(frozen=True)
class DiagnosticsCalibration:
    lambda_band: tuple[float, float]
    lambda_implausible_s: float
    lambda_stuck_s: float
    map_range_kPa: tuple[float, float]
    map_out_of_range_s: float
    map_max_deviation: float            # |MAP - model| / model
    map_implausible_s: float
    displacement_m3: float
    volumetric_efficiency: float
    frame_lost_cycles: float
    corrupt_errors: int
    corrupt_window_s: float
    firing_tdc_deg: tuple[float, ...]   # per cylinder, on the 720 deg cycle (CrankAngle)
    misfire_window_s: float
    misfire_phase_bins: int             # across the expansion stroke
    misfire_min_phase_bins: int
    misfire_max_deficit: float          # a cylinder's mean below the others' by this fraction of theirs
    misfire_min_torque_Nm: float
    misfire_s: float
    boost_max_deviation_kPa: float
    boost_deviation_s: float
    boost_overboost_kPa: float          # above the target: sets BOOST_DEVIATION on its own, faster
    boost_overboost_s: float

    @staticmethod
    def load(n: Node, cylinders: int) -> DiagnosticsCalibration:
        n.check_keys({c.lower() for c in CODES} | {"map_model"})
        sec = {c: n.section(c.lower()) for c in CODES}
        keys = {"LAMBDA_IMPLAUSIBLE": {"band", "debounce_s"}, "LAMBDA_STUCK": {"debounce_s"},
                "MAP_OUT_OF_RANGE": {"range_kPa", "debounce_s"}, "MAP_IMPLAUSIBLE": {"max_deviation", "debounce_s"},
                "ENGINE_FRAME_LOST": {"cycles"}, "ENGINE_FRAME_CORRUPT": {"errors", "window_s"},
                "MISFIRE": {"firing_tdc_deg", "window_s", "phase_bins", "min_phase_bins", "max_deficit",
                            "min_torque_Nm", "debounce_s"},
                "BOOST_DEVIATION": {"max_deviation_kPa", "debounce_s", "overboost_kPa", "overboost_debounce_s"}}
        for code, known in keys.items():
            sec[code].check_keys(known)
        model, mis = n.section("map_model"), sec["MISFIRE"]
        model.check_keys({"displacement_L", "volumetric_efficiency"})
        tdc = mis.numbers("firing_tdc_deg")
        if len(tdc) != cylinders or not all(0 <= a < 720 for a in tdc):
            raise mis.fail("firing_tdc_deg", f"expected {cylinders} angles (engine.cylinders) in [0, 720), got {tdc}")
        bins = int(mis.number("phase_bins", lo=1, hi=180))

        def debounce(code: str) -> float:
            return sec[code].number("debounce_s", lo=0, hi=600)

        return DiagnosticsCalibration(
            lambda_band=_interval(sec["LAMBDA_IMPLAUSIBLE"], "band", 0, 10),
            lambda_implausible_s=debounce("LAMBDA_IMPLAUSIBLE"),
            lambda_stuck_s=debounce("LAMBDA_STUCK"),
            map_range_kPa=_interval(sec["MAP_OUT_OF_RANGE"], "range_kPa", 0, 1000),
            map_out_of_range_s=debounce("MAP_OUT_OF_RANGE"),
            map_max_deviation=sec["MAP_IMPLAUSIBLE"].number("max_deviation", lo=0.01, hi=10),
            map_implausible_s=debounce("MAP_IMPLAUSIBLE"),
            displacement_m3=model.number("displacement_L", lo=0.01, hi=100) * 1e-3,
            volumetric_efficiency=model.number("volumetric_efficiency", lo=0.1, hi=2),
            frame_lost_cycles=sec["ENGINE_FRAME_LOST"].number("cycles", lo=1, hi=1000),
            corrupt_errors=int(sec["ENGINE_FRAME_CORRUPT"].number("errors", lo=1, hi=1000)),
            corrupt_window_s=sec["ENGINE_FRAME_CORRUPT"].number("window_s", lo=0.01, hi=600),
            firing_tdc_deg=tuple(tdc),
            misfire_window_s=mis.number("window_s", lo=0.05, hi=60),
            misfire_phase_bins=bins,
            misfire_min_phase_bins=int(mis.number("min_phase_bins", lo=1, hi=bins)),
            misfire_max_deficit=mis.number("max_deficit", lo=0.01, hi=10),
            misfire_min_torque_Nm=mis.number("min_torque_Nm", lo=0, hi=10000),
            misfire_s=debounce("MISFIRE"),
            boost_max_deviation_kPa=sec["BOOST_DEVIATION"].number("max_deviation_kPa", lo=1, hi=400),
            boost_deviation_s=debounce("BOOST_DEVIATION"),
            boost_overboost_kPa=sec["BOOST_DEVIATION"].number("overboost_kPa", lo=1, hi=400),
            boost_overboost_s=sec["BOOST_DEVIATION"].number("overboost_debounce_s", lo=0, hi=600),
        )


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
        self.debounce = {"LAMBDA_IMPLAUSIBLE": Debounce(d.lambda_implausible_s), "LAMBDA_STUCK": Debounce(d.lambda_stuck_s),
                         "MAP_OUT_OF_RANGE": Debounce(d.map_out_of_range_s), "MAP_IMPLAUSIBLE": Debounce(d.map_implausible_s),
                         "BOOST_DEVIATION": Debounce(d.boost_deviation_s)}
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
        fuelling = i.fuel_desired_mg > 0
        model = None
        if i.air_mg > 0:
            # Speed density backwards: p = m R T / (eta_v V_d / n_cyl), m the air per cylinder and
            # cycle (the MAF less what fills the boost volume: the air the fuel is metered for).
            T_K = e.intake_temp_degC + 273.15
            model = self.map_model_kPa = (i.air_mg * 1e-6 * c.cylinders * c.R_air * T_K
                                          / (d.volumetric_efficiency * d.displacement_m3) * 1e-3)
        return {
            "LAMBDA_IMPLAUSIBLE": fuelling and not d.lambda_band[0] <= e.lambda_ <= d.lambda_band[1],
            "LAMBDA_STUCK": fuelling and i.lambda_trim_at_limit,
            "MAP_OUT_OF_RANGE": not d.map_range_kPa[0] <= e.map_kPa <= d.map_range_kPa[1],
            "MAP_IMPLAUSIBLE": model is not None and abs(e.map_kPa - model) > d.map_max_deviation * model,
            "BOOST_DEVIATION": i.boost_target_kPa > 0 and abs(e.boost_kPa - i.boost_target_kPa) > d.boost_max_deviation_kPa,
            "overboost": i.boost_target_kPa > 0 and e.boost_kPa - i.boost_target_kPa > d.boost_overboost_kPa,
        }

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
        s = self.first_set_s
        return Fallbacks(
            open_loop_fuel="LAMBDA_IMPLAUSIBLE" in s or "LAMBDA_STUCK" in s,
            # The latest model value; none yet (no air estimate): the sensor's.
            map_substitute_kPa=self.map_model_kPa if "MAP_OUT_OF_RANGE" in s or "MAP_IMPLAUSIBLE" in s else None,
            fuel_cut_cylinders=self.misfire_cylinders,
            boost_limp_home="BOOST_DEVIATION" in s)

    def fallback_text(self, code: str) -> str:
        open_loop, map_model = "open-loop fuel", "MAP from the MAF (speed density) for the spark and cam maps"
        return {
            "LAMBDA_IMPLAUSIBLE": open_loop,
            "LAMBDA_STUCK": open_loop,
            "MAP_OUT_OF_RANGE": map_model,
            "MAP_IMPLAUSIBLE": map_model,
            "ENGINE_FRAME_LOST": f"none (the watchdog's safe state after {self.cal.watchdog_s * 1e3:.0f} ms of silence)",
            "ENGINE_FRAME_CORRUPT": "none (a bad frame's values are not used)",
            "MISFIRE": f"fuel cut on cylinder(s) {cylinders_text(self.misfire_cylinders)}",
            "BOOST_DEVIATION": "boost limp-home (wastegate open, no boost target)",
        }[code]

    def frame_values(self) -> dict[str, float]:
        """ECU_Diag's payload."""
        return {**{signal_name(c): float(c in self.first_set_s) for c in CODES},
                "MisfireCylinders": float(self.misfire_cylinders), "DtcCount": float(len(self.first_set_s))}
