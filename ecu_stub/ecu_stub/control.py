"""The ECU's control laws, free of I/O so that they can be tested alone: maps,
PI controllers, fuel (feed-forward from air mass, PI trim on lambda, x-tau
wall-wetting compensation), boost (PI on the wastegate), spark and cam maps.
One call of `Ecu.step` is one 10 ms task; every rate uses the simulated time
step `dt_s`, so the laws behave the same at any real-time factor. The
diagnostics (diagnostics.py) switch parts of them to their fallbacks."""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from pathlib import Path

from .diagnostics import DiagnosticsCalibration, Fallbacks
from .yaml_file import Node, load


@dataclass(frozen=True)
class Map1D:
    """Piecewise-linear table, clamped at its ends."""

    x: tuple[float, ...]
    y: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.x) != len(self.y) or any(b <= a for a, b in zip(self.x, self.x[1:])):
            raise ValueError("a map needs as many y as x values, x strictly increasing")

    def __call__(self, v: float) -> float:
        if v <= self.x[0]:
            return self.y[0]
        if v >= self.x[-1]:
            return self.y[-1]
        i = bisect.bisect_right(self.x, v)
        x0, x1, y0, y1 = self.x[i - 1], self.x[i], self.y[i - 1], self.y[i]
        return y0 + (y1 - y0) * (v - x0) / (x1 - x0)


def _map(node: Node, section: str, x_key: str, y_key: str) -> Map1D:
    s = node.section(section)
    try:
        return Map1D(tuple(s.numbers(x_key)), tuple(s.numbers(y_key)))
    except ValueError as e:
        raise s.fail(y_key, f"{e} ('{x_key}' and '{y_key}')") from e


@dataclass
class PI:
    """PI with conditional integration: the integral stops while the output saturates."""

    kp: float
    ki: float
    lo: float
    hi: float
    integral: float = 0.0
    at_limit: bool = False  # the last step wanted past a limit (its integral held there)

    def step(self, error: float, dt_s: float, feedforward: float = 0.0) -> float:
        unsat = feedforward + self.kp * error + self.ki * (self.integral + error * dt_s)
        self.at_limit = not self.lo < unsat < self.hi
        if not self.at_limit or (unsat >= self.hi and error < 0) or (unsat <= self.lo and error > 0):
            self.integral += error * dt_s
        return min(max(feedforward + self.kp * error + self.ki * self.integral, self.lo), self.hi)

    def reset(self) -> None:
        self.integral = 0.0
        self.at_limit = False


# The keys of each section but diagnostics (diagnostics.py checks its own), checked before any is
# read: a mistyped key is named where it is, not taken for a missing one or passed over.
SECTIONS: dict[str, tuple[str, ...]] = {
    "engine": ("cylinders", "afr_stoich", "film_fraction", "film_tau_s", "boost_volume_L", "R_air_J_kgK"),
    "throttle": ("pedal_pct", "throttle_pct"),
    "boost": ("pedal_pct", "target_kPa", "feedforward_pct", "kp_pct_per_kPa", "ki_pct_per_kPa_s"),
    "lambda": ("target", "kp", "ki_per_s", "trim_limit", "maf_filter_s", "pressure_filter_s"),
    "spark": ("map_kPa", "advance_deg", "offset_deg"),
    "cams": ("map_kPa", "intake_deg", "exhaust_deg"),
    "safe_state": ("throttle_pct", "wastegate_pct", "spark_deg", "fuel_mg"),
}


@dataclass(frozen=True)
class Calibration:
    period_s: float
    cylinders: int
    afr_stoich: float
    film_fraction: float
    film_tau_s: float
    watchdog_s: float
    throttle: Map1D            # pedal % -> throttle %
    boost_target: Map1D        # pedal % -> kPa (0: off)
    boost_feedforward: Map1D   # pedal % -> wastegate %
    boost_kp: float
    boost_ki: float
    lambda_target: float
    lambda_kp: float
    lambda_ki: float
    trim_limit: float
    maf_filter_s: float
    boost_volume_m3: float     # compressor outlet + charge-air cooler: filled through the MAF
    R_air: float
    pressure_filter_s: float
    spark: Map1D               # MAP kPa -> deg
    spark_offset_deg: float    # added to the whole map: a global trim, what a spark sweep varies
    cam_intake: Map1D          # MAP kPa -> deg
    cam_exhaust: Map1D
    safe: dict[str, float]
    diagnostics: DiagnosticsCalibration

    @staticmethod
    def load(path: str | Path) -> Calibration:
        n = load(path)
        n.check_keys({"period_ms", "watchdog_ms", "diagnostics", *SECTIONS})
        for section, keys in SECTIONS.items():
            n.section(section).check_keys(keys)
        eng, boost, lam, safe = n.section("engine"), n.section("boost"), n.section("lambda"), n.section("safe_state")
        cylinders = int(eng.number("cylinders", lo=1, hi=16))
        return Calibration(
            period_s=n.number("period_ms", lo=1, hi=1000) * 1e-3,
            cylinders=cylinders,
            afr_stoich=eng.number("afr_stoich", lo=1, hi=30),
            film_fraction=eng.number("film_fraction", lo=0, hi=0.95),
            film_tau_s=eng.number("film_tau_s", lo=1e-3, hi=10),
            watchdog_s=n.number("watchdog_ms", lo=1, hi=60000) * 1e-3,
            throttle=_map(n, "throttle", "pedal_pct", "throttle_pct"),
            boost_target=_map(n, "boost", "pedal_pct", "target_kPa"),
            boost_feedforward=_map(n, "boost", "pedal_pct", "feedforward_pct"),
            boost_kp=boost.number("kp_pct_per_kPa", lo=0, hi=100),
            boost_ki=boost.number("ki_pct_per_kPa_s", lo=0, hi=1000),
            lambda_target=lam.number("target", lo=0.7, hi=1.5),
            lambda_kp=lam.number("kp", lo=0, hi=10),
            lambda_ki=lam.number("ki_per_s", lo=0, hi=100),
            trim_limit=lam.number("trim_limit", lo=0, hi=1),
            maf_filter_s=lam.number("maf_filter_s", lo=0, hi=1),
            boost_volume_m3=eng.number("boost_volume_L", lo=0, hi=100) * 1e-3,
            R_air=eng.number("R_air_J_kgK", lo=100, hi=1000),
            pressure_filter_s=lam.number("pressure_filter_s", lo=1e-3, hi=1),
            spark=_map(n, "spark", "map_kPa", "advance_deg"),
            spark_offset_deg=n.section("spark").number("offset_deg", 0.0, lo=-30, hi=30),
            cam_intake=_map(n, "cams", "map_kPa", "intake_deg"),
            cam_exhaust=_map(n, "cams", "map_kPa", "exhaust_deg"),
            safe={k: safe.number(k) for k in SECTIONS["safe_state"]},
            diagnostics=DiagnosticsCalibration.load(n.section("diagnostics"), cylinders),
        )


@dataclass(frozen=True)
class EngineData:
    """What the ECU reads from the engine frames (DBC units)."""

    speed_rpm: float
    map_kPa: float
    boost_kPa: float
    maf_g_s: float
    lambda_: float
    intake_temp_degC: float


@dataclass
class Commands:
    throttle_pct: float
    wastegate_pct: float
    cam_intake_deg: float
    cam_exhaust_deg: float
    spark_deg: list[float]
    fuel_mg: list[float]


@dataclass
class Internals:
    """ECU variables worth logging beside the bus traffic."""

    boost_target_kPa: float = 0.0
    air_mg: float = 0.0
    fuel_desired_mg: float = 0.0
    lambda_trim: float = 0.0
    lambda_trim_at_limit: bool = False  # its PI held at +-trim_limit
    film_mg: float = 0.0


class Lowpass:
    """First-order filter, exact for a held input over one step."""

    def __init__(self) -> None:
        self.value: float | None = None

    @staticmethod
    def step_value(previous: float | None, x: float, dt_s: float, tau_s: float) -> float:
        if previous is None or tau_s <= 0.0:
            return x
        return previous + (x - previous) * (1.0 - math.exp(-dt_s / tau_s))

    def step(self, x: float, dt_s: float, tau_s: float) -> float:
        self.value = self.step_value(self.value, x, dt_s, tau_s)
        return self.value


class WallWetting:
    """Inverse x-tau model (Aquino): injects so that the fuel reaching the
    cylinder, (1 - X) m_inj + film evaporation, is the desired mass."""

    def __init__(self, fraction: float, tau_s: float, settled: bool = False) -> None:
        self.x, self.tau_s = fraction, tau_s
        # Estimated film mass per cylinder: none on a cold engine; on a warm one (a run from a
        # saved state) the film that the first desired fuel holds in balance, set at the first call.
        self.film_mg = 0.0
        self.settle = settled

    def injection(self, desired_mg: float, cycles_per_s: float, dt_s: float) -> float:
        if self.settle:
            # Balance: evaporation M / tau = X m_inj f_c with m_inj = desired.
            self.film_mg, self.settle = self.x * desired_mg * cycles_per_s * self.tau_s, False
        evaporation_per_cycle = self.film_mg / (self.tau_s * cycles_per_s) if cycles_per_s > 0 else 0.0
        inject = max(0.0, (desired_mg - evaporation_per_cycle) / (1.0 - self.x))
        # dM/dt = X mdot_inj - M / tau, mdot_inj = m_inj * cycles per second
        self.film_mg += dt_s * (self.x * inject * cycles_per_s - self.film_mg / self.tau_s)
        self.film_mg = max(self.film_mg, 0.0)
        return inject


@dataclass
class Ecu:
    cal: Calibration
    internals: Internals = field(default_factory=Internals)
    warm_engine: bool = False  # the engine starts from a saved, settled state (its wall film there)

    def __post_init__(self) -> None:
        self.boost_pi = PI(self.cal.boost_kp, self.cal.boost_ki, 0.0, 100.0)
        lim = self.cal.trim_limit
        self.lambda_pi = PI(self.cal.lambda_kp, self.cal.lambda_ki, -lim, lim)
        self.film = WallWetting(self.cal.film_fraction, self.cal.film_tau_s, settled=self.warm_engine)
        self.maf_g_s: float | None = None
        self.boost_f_kPa: float | None = None  # filtered boost pressure
        self.boost_rate = Lowpass()

    def step(self, engine: EngineData, pedal_pct: float, dt_s: float, fallbacks: Fallbacks = Fallbacks()) -> Commands:
        c, i = self.cal, self.internals
        throttle = c.throttle(pedal_pct)

        target = 0.0 if fallbacks.boost_limp_home else c.boost_target(pedal_pct)
        i.boost_target_kPa = target
        if target <= 0.0:
            self.boost_pi.reset()
            wastegate = 100.0
        else:
            # Less opening raises boost: the controller output is subtracted.
            ff = c.boost_feedforward(pedal_pct)
            self.boost_pi.lo, self.boost_pi.hi = ff - 100.0, ff
            wastegate = ff - self.boost_pi.step(target - engine.boost_kPa, dt_s)
            wastegate = min(max(wastegate, 0.0), 100.0)

        # Air per cylinder and cycle: the (filtered) MAF less what fills the
        # volume between compressor and throttle while boost changes
        # (dm/dt = V/(R T) dp/dt), which the MAF sees but the cylinders do not.
        maf = Lowpass.step_value(self.maf_g_s, engine.maf_g_s, dt_s, c.maf_filter_s)
        boost = Lowpass.step_value(self.boost_f_kPa, engine.boost_kPa, dt_s, c.pressure_filter_s)
        dp_dt = (boost - self.boost_f_kPa) / dt_s if self.boost_f_kPa is not None else 0.0
        self.maf_g_s, self.boost_f_kPa = maf, boost
        T_K = engine.intake_temp_degC + 273.15
        filling_g_s = c.boost_volume_m3 / (c.R_air * T_K) * self.boost_rate.step(dp_dt * 1e3, dt_s, c.pressure_filter_s) * 1e3
        cycles_per_s = engine.speed_rpm / 120.0
        air_mg = max(0.0, maf - filling_g_s) * 1e3 / (c.cylinders * cycles_per_s) if cycles_per_s > 1.0 else 0.0
        # The air of cylinders cut off passes unburned: the exhaust then reads n / firing times
        # the firing cylinders' lambda, which is what the trim holds at target.
        cut = [bool(fallbacks.fuel_cut_cylinders >> k & 1) for k in range(c.cylinders)]
        firing = c.cylinders - sum(cut)
        lambda_exhaust_target = c.lambda_target * c.cylinders / firing if firing else c.lambda_target
        if fallbacks.open_loop_fuel:
            self.lambda_pi.reset()
        # Lean (lambda above target) -> positive error -> more fuel.
        closed_loop = air_mg > 0 and not fallbacks.open_loop_fuel
        trim = self.lambda_pi.step(engine.lambda_ - lambda_exhaust_target, dt_s) if closed_loop else 0.0
        desired = air_mg / (c.afr_stoich * c.lambda_target) * (1.0 + trim)
        fuel = self.film.injection(desired, cycles_per_s, dt_s)
        i.air_mg, i.fuel_desired_mg, i.lambda_trim, i.film_mg = air_mg, desired, trim, self.film.film_mg
        i.lambda_trim_at_limit = closed_loop and self.lambda_pi.at_limit

        map_kPa = fallbacks.map_substitute_kPa if fallbacks.map_substitute_kPa is not None else engine.map_kPa
        spark = c.spark(map_kPa) + c.spark_offset_deg
        return Commands(throttle, wastegate, c.cam_intake(map_kPa), c.cam_exhaust(map_kPa),
                        [spark] * c.cylinders, [0.0 if off else fuel for off in cut])

    def safe_commands(self) -> Commands:
        s = self.cal.safe
        self.boost_pi.reset()
        self.lambda_pi.reset()
        return Commands(s["throttle_pct"], s["wastegate_pct"], 0.0, 0.0, [s["spark_deg"]] * self.cal.cylinders,
                        [s["fuel_mg"]] * self.cal.cylinders)
