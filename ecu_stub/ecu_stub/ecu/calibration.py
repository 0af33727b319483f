"""The ECU calibration file (configs/ecu/ecu_stub.yaml): its maps, the control laws' gains and
limits, the safe state and the diagnostics' thresholds, each key checked where it is written."""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from pathlib import Path

from ..common.yaml_file import Node, load
from .dtcs import DiagnosticsCalibration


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
