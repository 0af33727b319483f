"""The diagnostic trouble codes, each declared once: its code (its ECU_Diag bit is its place in
DTCS), the keys of its calibration section, its condition, its debounce, its fallback and the
words for each. The diagnostics, the calibration file's checks, the ECU log and the table in
docs/diagnostics.md (`dtc_table`, checked by tests/docs/test_dtc_table.py) all read DTCS."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from typing import Protocol

from ..common.yaml_file import Node
from .types import EngineData, Internals

DIAG_FRAME = "ECU_Diag"
# The frames whose silence ENGINE_FRAME_LOST names (the simulator's frames the ECU reads).
ENGINE_FRAMES = ("ENG_Speed", "ENG_Torque", "ENG_Intake", "ENG_Lambda", "ENG_Exhaust")


class Fallback(Enum):
    """What a set code switches the control laws to (types.Fallbacks carries them to the laws)."""

    NONE = "none"
    OPEN_LOOP_FUEL = "open-loop fuel"
    MAP_MODEL = "MAP from the MAF (speed density) for the spark and cam maps"
    FUEL_CUT = "fuel cut"
    BOOST_LIMP_HOME = "boost limp-home (wastegate open, no boost target)"


# A code's condition on one task's engine data, the laws' internals of the task before, the
# thresholds and the speed-density MAP (None without an air estimate).
Condition = Callable[[EngineData, Internals, "DiagnosticsCalibration", "float | None"], bool]


class Laws(Protocol):
    """What of the whole calibration (calibration.Calibration) the words quote."""

    watchdog_s: float
    trim_limit: float


Words = Callable[["DiagnosticsCalibration", Laws], str]


@dataclass(frozen=True)
class Dtc:
    code: str
    keys: frozenset[str]             # of its calibration section, diagnostics.<code in lower case>
    fallback: Fallback
    condition_text: Words            # docs/diagnostics.md's condition column
    debounce_text: Words
    fallback_doc: Words              # the table's fallback column (the ECU log says `fallback.value`)
    debounce_s: str | None = None    # the DiagnosticsCalibration field it is debounced in time by
    condition: Condition | None = None  # None: checked by Diagnostics itself (frames, misfire)
    # The ECU log's words for its fallback, from the calibration and the misfiring cylinders'
    # mask; None: `fallback.value`.
    log_text: Callable[[Laws, int], str] | None = None

    @property
    def section(self) -> str:
        return self.code.lower()


def _pct(x: float) -> str:
    return f"{x * 100:g} %"


def _s(x: float) -> str:
    return f"{x:g} s"


DTCS: tuple[Dtc, ...] = (
    Dtc("LAMBDA_IMPLAUSIBLE", frozenset({"band", "debounce_s"}), Fallback.OPEN_LOOP_FUEL,
        lambda d, c: f"lambda outside [{d.lambda_band[0]:g}, {d.lambda_band[1]:g}] while fuelling",
        lambda d, c: _s(d.lambda_implausible_s), lambda d, c: "open-loop fuel: trim 0, its PI reset",
        "lambda_implausible_s",
        lambda e, i, d, model: i.fuel_desired_mg > 0 and not d.lambda_band[0] <= e.lambda_ <= d.lambda_band[1]),
    Dtc("LAMBDA_STUCK", frozenset({"debounce_s"}), Fallback.OPEN_LOOP_FUEL,
        lambda d, c: f"the lambda trim's PI held at its limit, +-{_pct(c.trim_limit)} (a sensor stuck lean or rich)",
        lambda d, c: _s(d.lambda_stuck_s), lambda d, c: "open-loop fuel",
        "lambda_stuck_s", lambda e, i, d, model: i.fuel_desired_mg > 0 and i.lambda_trim_at_limit),
    Dtc("MAP_OUT_OF_RANGE", frozenset({"range_kPa", "debounce_s"}), Fallback.MAP_MODEL,
        lambda d, c: f"MAP outside [{d.map_range_kPa[0]:g}, {d.map_range_kPa[1]:g}] kPa",
        lambda d, c: _s(d.map_out_of_range_s),
        lambda d, c: ("MAP by speed density for the spark and cam maps: m_air n_cyl R T / (eta_v V_d), m_air the "
                      "ECU's air per cylinder and cycle (filtered MAF less the boost volume's filling), eta_v "
                      f"{d.volumetric_efficiency:g}, V_d {d.displacement_m3 * 1e3:g} L"),
        "map_out_of_range_s", lambda e, i, d, model: not d.map_range_kPa[0] <= e.map_kPa <= d.map_range_kPa[1]),
    Dtc("MAP_IMPLAUSIBLE", frozenset({"max_deviation", "debounce_s"}), Fallback.MAP_MODEL,
        lambda d, c: f"MAP more than {_pct(d.map_max_deviation)} from that estimate",
        lambda d, c: _s(d.map_implausible_s), lambda d, c: "as MAP_OUT_OF_RANGE",
        "map_implausible_s",
        lambda e, i, d, model: model is not None and abs(e.map_kPa - model) > d.map_max_deviation * model),
    Dtc("ENGINE_FRAME_LOST", frozenset({"cycles"}), Fallback.NONE,
        lambda d, c: f"{', '.join(ENGINE_FRAMES[:-1])} or {ENGINE_FRAMES[-1]} silent for {d.frame_lost_cycles:g} "
                     "of its cycles",
        lambda d, c: f"the {d.frame_lost_cycles:g} cycles",
        lambda d, c: f"none: the watchdog's safe state at {c.watchdog_s * 1e3:.0f} ms",
        log_text=lambda c, misfiring: f"none (the watchdog's safe state after {c.watchdog_s * 1e3:.0f} ms of silence)"),
    Dtc("ENGINE_FRAME_CORRUPT", frozenset({"errors", "window_s"}), Fallback.NONE,
        lambda d, c: f"{d.corrupt_errors} bad engine frames (checksum, length, counter) within {_s(d.corrupt_window_s)}",
        lambda d, c: f"the {d.corrupt_errors} in {_s(d.corrupt_window_s)}",
        lambda d, c: "none: a bad frame's values are not used",
        log_text=lambda c, misfiring: "none (a bad frame's values are not used)"),
    Dtc("MISFIRE", frozenset({"firing_tdc_deg", "window_s", "phase_bins", "min_phase_bins", "max_deficit",
                              "min_torque_Nm", "debounce_s"}), Fallback.FUEL_CUT,
        lambda d, c: (f"a cylinder's mean instantaneous torque in its expansion strokes over the last "
                      f"{_s(d.misfire_window_s)} below the others' by more than {_pct(d.misfire_max_deficit)} of "
                      f"theirs (they above {d.misfire_min_torque_Nm:g} N m); MisfireCylinders says which"),
        lambda d, c: _s(d.misfire_s),
        lambda d, c: ("fuel cut on those cylinders; the trim then holds the exhaust at n / firing times the target "
                      "(their air passes unburned)"),
        log_text=lambda c, misfiring: f"fuel cut on cylinder(s) {cylinders_text(misfiring)}"),
    Dtc("BOOST_DEVIATION", frozenset({"max_deviation_kPa", "debounce_s", "overboost_kPa", "overboost_debounce_s"}),
        Fallback.BOOST_LIMP_HOME,
        lambda d, c: (f"boost target above 0 and boost more than {d.boost_max_deviation_kPa:g} kPa from it; or more "
                      f"than {d.boost_overboost_kPa:g} kPa above it (over-boost: a wastegate stuck shut; the closed "
                      "loop overshoots by less than 5 kPa)"),
        lambda d, c: f"{d.boost_deviation_s:.1f} s; over-boost {_s(d.boost_overboost_s)}",
        lambda d, c: "boost limp-home: wastegate open, target 0",
        "boost_deviation_s",
        lambda e, i, d, model: (i.boost_target_kPa > 0
                                and abs(e.boost_kPa - i.boost_target_kPa) > d.boost_max_deviation_kPa)),
)
CODES = tuple(dtc.code for dtc in DTCS)  # in ECU_Diag's bit order
DTC = {dtc.code: dtc for dtc in DTCS}


def signal_name(code: str) -> str:
    """The code's 1-bit ECU_Diag signal: LAMBDA_STUCK -> DtcLambdaStuck."""
    return "Dtc" + "".join(word.capitalize() for word in code.split("_"))


def cylinders_text(mask: int) -> str:
    return ", ".join(str(c + 1) for c in range(mask.bit_length()) if mask >> c & 1)


def dtc_table(d: DiagnosticsCalibration, laws: Laws) -> str:
    """docs/diagnostics.md's table of the codes, with the calibration's values."""
    rows = [f"| {dtc.code} ({bit}) | {dtc.condition_text(d, laws)} | {dtc.debounce_text(d, laws)} | "
            f"{dtc.fallback_doc(d, laws)} |" for bit, dtc in enumerate(DTCS)]
    return "\n".join(["| code (ECU_Diag bit) | condition | debounce | fallback |", "|---|---|---|---|", *rows]) + "\n"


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
        n.check_keys({dtc.section for dtc in DTCS} | {"map_model"})
        sec = {dtc.code: n.section(dtc.section) for dtc in DTCS}
        for dtc in DTCS:
            sec[dtc.code].check_keys(dtc.keys)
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
