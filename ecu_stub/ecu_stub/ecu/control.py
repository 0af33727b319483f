"""The ECU's control laws, free of I/O so that they can be tested alone: maps,
PI controllers, fuel (feed-forward from air mass, PI trim on lambda, x-tau
wall-wetting compensation), boost (PI on the wastegate), spark and cam maps.
One call of `Ecu.step` is one 10 ms task; every rate uses the simulated time
step `dt_s`, so the laws behave the same at any real-time factor. The
diagnostics (diagnostics.py) switch parts of them to their fallbacks."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .calibration import Calibration
from .types import Commands, EngineData, Fallbacks, Internals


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
