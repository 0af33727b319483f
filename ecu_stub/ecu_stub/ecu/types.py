"""The data the ECU's parts hand each other: what it reads of the engine, what its laws command,
their internals worth logging, and what the diagnostics switch the laws to. Here, in one module
below both, so that the control laws and the diagnostics need not know each other."""

from __future__ import annotations

from dataclasses import dataclass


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


@dataclass(frozen=True)
class Fallbacks:
    """What the control laws do instead while codes are set."""

    open_loop_fuel: bool = False              # lambda trim held at 0, its PI reset
    map_substitute_kPa: float | None = None   # for the spark and cam maps, in place of the MAP sensor
    fuel_cut_cylinders: int = 0               # bit c-1: no fuel to cylinder c
    boost_limp_home: bool = False             # no boost target, the wastegate open
