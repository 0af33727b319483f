"""The ECU's diagnostics alone (no bus) on synthetic engine data: each code
sets after its debounce and not before and stays set, its fallback changes
the commands, nominal data sets none, the misfire check against the 10 ms
sampling's aliasing; the ECU_Diag frame, the bus view's frame checks and the
calibration file's errors."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import pytest

from ecu_stub.bus.frames import FrameCodec
from ecu_stub.common.errors import ConfigError
from ecu_stub.ecu.calibration import Calibration
from ecu_stub.ecu.control import Ecu
from ecu_stub.ecu.diagnostics import BusChecks, Diagnostics
from ecu_stub.ecu.dtcs import CODES, signal_name
from ecu_stub.ecu.types import Commands, EngineData, Fallbacks, Internals

ROOT = Path(__file__).resolve().parents[2]
CAL_FILE = ROOT / "configs/ecu/ecu_stub.yaml"
CAL = Calibration.load(CAL_FILE)
CODEC = FrameCodec(ROOT / "configs/engine.dbc")
DT_S = 0.01
# The engine frames the ECU reads, with their cycles (configs/engine.dbc).
FRAMES = {"ENG_Speed": 0.01, "ENG_Torque": 0.01, "ENG_Intake": 0.01, "ENG_Lambda": 0.01, "ENG_Exhaust": 0.02}
TDC_DEG = (0.0, 540.0, 180.0, 360.0)  # cylinders 1..4, firing order 1-3-4-2

# Steady part load at 2500 rpm, 12 % throttle (pedal 20 %), as the closed loop runs it (README).
PART_LOAD = EngineData(speed_rpm=2500.0, map_kPa=46.0, boost_kPa=101.3, maf_g_s=20.0, lambda_=1.0, intake_temp_degC=53.0)
# The ECU's internals there: 210 mg of air per cylinder and cycle, its settled +4 % trim.
PART_LOAD_ECU = Internals(boost_target_kPa=0.0, air_mg=210.0, fuel_desired_mg=14.9, lambda_trim=0.04, film_mg=3.0)


def stroke_torque_Nm(phase_deg: float) -> float:
    """Combustion torque through a firing cylinder's expansion stroke: peaks ~35 deg after TDC."""
    return 535.0 * math.sin(math.radians(phase_deg)) * math.exp(-phase_deg / 45.0)


def in_expansion(crank_deg: float) -> tuple[int, float]:
    """The cylinder (0-based) in its expansion stroke, and the angle after its firing TDC."""
    return next((c, (crank_deg - tdc) % 720.0) for c, tdc in enumerate(TDC_DEG) if (crank_deg - tdc) % 720.0 < 180.0)


def instantaneous_torque_Nm(crank_deg: float, misfiring: tuple[int, ...] = (), load: float = 1.0) -> float:
    """A 4-cylinder's brake torque: friction and pumping (-20 N m), plus the combustion torque of
    the cylinder in its expansion stroke unless it misfires (the gas spring's compression and
    expansion cancel between cylinders). About 46 N m mean at part load (load 1)."""
    cyl, phase = in_expansion(crank_deg)
    return -20.0 + (0.0 if cyl in misfiring else load * stroke_torque_Nm(phase))


def crank_at(t_s: float, speed_rpm: float, misfiring: tuple[int, ...] = (), load: float = 1.0) -> list[tuple[float, float]]:
    angle = (6.0 * speed_rpm * t_s) % 720.0  # deg per s = 6 x rpm
    return [(angle, instantaneous_torque_Nm(angle, misfiring, load))]


def nominal_bus(k: int, crank: list[tuple[float, float]] = ()) -> BusChecks:
    """Every frame in time: the 20 ms one is one task old every other task."""
    return BusChecks({n: (0.01 if c > 0.01 and k % 2 else 0.0) for n, c in FRAMES.items()}, 0, crank)


Sample = tuple[EngineData, Internals, BusChecks]


def run(seconds: float, at: Callable[[int, float], Sample], diag: Diagnostics | None = None) -> Diagnostics:
    """Diagnostics alone, one task per 10 ms; `at(k, t)` gives the task's inputs."""
    diag = diag or Diagnostics(CAL, FRAMES)
    for k in range(round(seconds / DT_S)):
        diag.step(*at(k, k * DT_S), DT_S)
    return diag


def part_load(k: int, t: float, engine: EngineData = PART_LOAD, ecu: Internals = PART_LOAD_ECU,
              bus: BusChecks | None = None) -> Sample:
    return engine, ecu, bus or nominal_bus(k, crank_at(t, engine.speed_rpm))


FAULT_AT_S = 1.0


def _after(t: float, faulty: Sample, k: int) -> Sample:
    return faulty if t >= FAULT_AT_S - 1e-9 else part_load(k, t)


# code -> (inputs with its fault from t = 1 s, when it must set). Debounces: configs/ecu/ecu_stub.yaml.

FAULTS: dict[str, tuple[Callable[[int, float], Sample], float]] = {
    "LAMBDA_IMPLAUSIBLE": (lambda k, t: _after(t, part_load(k, t, replace(PART_LOAD, lambda_=1.8)), k), 1.5),
    "LAMBDA_STUCK": (lambda k, t: _after(t, part_load(k, t, ecu=replace(PART_LOAD_ECU, lambda_trim=0.25,
                                                                         lambda_trim_at_limit=True)), k), 1.3),
    "MAP_OUT_OF_RANGE": (lambda k, t: _after(t, part_load(k, t, replace(PART_LOAD, map_kPa=5.0)), k), 1.1),
    # A drifting sensor: 60 % high against the speed-density model's 44.6 kPa.
    "MAP_IMPLAUSIBLE": (lambda k, t: _after(t, part_load(k, t, replace(PART_LOAD, map_kPa=71.0)), k), 1.5),
    # ENG_Lambda's frames from 1.00 s lost: silent 0.03 s (three cycles) at 1.02 s.
    "ENGINE_FRAME_LOST": (lambda k, t: _after(t, part_load(k, t, bus=BusChecks(
        {**nominal_bus(k).silent_s, "ENG_Lambda": t - 0.99}, 0, crank_at(t, 2500.0))), k), 1.02),
    # One bad frame at 1.0 s, another at 1.5 s: two within 1 s.
    "ENGINE_FRAME_CORRUPT": (lambda k, t: part_load(k, t, bus=replace(nominal_bus(k, crank_at(t, 2500.0)),
                                                                      faults=int(k in (100, 150)))), 1.5),
    "BOOST_DEVIATION": (lambda k, t: _after(t, part_load(k, t, ecu=replace(PART_LOAD_ECU, boost_target_kPa=160.0)), k),
                        4.0),
}


def test_over_boost_sets_the_boost_code_after_its_own_shorter_debounce() -> None:
    """A wastegate stuck shut: 20 kPa over the 160 kPa target from 1 s, set after 0.3 s (not 3 s)."""
    over = part_load(0, 0.0, replace(PART_LOAD, boost_kPa=180.0), replace(PART_LOAD_ECU, boost_target_kPa=160.0))
    diag = run(2.0, lambda k, t: _after(t, (over[0], over[1], nominal_bus(k, crank_at(t, 2500.0))), k))
    assert diag.first_set_s == {"BOOST_DEVIATION": pytest.approx(1.3, abs=1e-9)}


@pytest.mark.parametrize("code", list(FAULTS))
def test_each_code_sets_after_its_debounce_and_not_before(code: str) -> None:
    at, expected_s = FAULTS[code]
    diag = run(expected_s + 0.5, at)
    assert diag.first_set_s[code] == pytest.approx(expected_s, abs=1e-9)  # at that task: not one before
    # Only the map codes come together (an out-of-range MAP is far from the model too).
    others = set(diag.first_set_s) - {code}
    assert others <= ({"MAP_IMPLAUSIBLE"} if code == "MAP_OUT_OF_RANGE" else set())


def test_the_frame_lost_check_counts_each_frames_own_cycles() -> None:
    """ENG_Exhaust (20 ms) last at 0.98 s: its frames at 1.00, 1.02, 1.04 s lost: set at 1.04 s."""
    def at(k: int, t: float) -> Sample:
        silent = nominal_bus(k).silent_s
        lost = {"ENG_Exhaust": t - 0.98} if t > 0.99 else {}
        return part_load(k, t, bus=BusChecks({**silent, **lost}, 0, crank_at(t, 2500.0)))
    assert run(1.1, at).first_set_s["ENGINE_FRAME_LOST"] == pytest.approx(1.04, abs=1e-9)


def test_an_interrupted_condition_starts_its_debounce_again_and_a_set_code_stays_set() -> None:
    def flicker(k: int, t: float) -> Sample:  # lambda out of band for 0.4 s, in for one task, out for 0.4 s
        return part_load(k, t, replace(PART_LOAD, lambda_=1.0 if k == 40 else 1.8))
    assert "LAMBDA_IMPLAUSIBLE" not in run(0.8, flicker).first_set_s
    corrupt = run(2.0, lambda k, t: part_load(k, t, bus=replace(nominal_bus(k), faults=int(k in (0, 100)))))
    assert "ENGINE_FRAME_CORRUPT" not in corrupt.first_set_s  # 1 s apart: not within the window

    at, _ = FAULTS["LAMBDA_IMPLAUSIBLE"]
    diag = run(2.0, at)
    diag = run(3.0, part_load, diag)  # the sensor is back
    assert diag.first_set_s == {"LAMBDA_IMPLAUSIBLE": pytest.approx(1.5)}
    assert diag.fallbacks.open_loop_fuel
    assert diag.frame_values()[signal_name("LAMBDA_IMPLAUSIBLE")] == 1.0


def test_the_safe_state_runs_the_bus_checks_only() -> None:
    """No engine data (the watchdog's safe state): the plausibility checks hold off."""
    diag = Diagnostics(CAL, FRAMES)
    for k in range(100):
        diag.step(None, PART_LOAD_ECU, BusChecks({"ENG_Speed": 0.11 + k * DT_S}, 0), DT_S)
    assert set(diag.first_set_s) == {"ENGINE_FRAME_LOST"}


# --- misfire and the 10 ms sampling ----------------------------------------------------------


def test_at_2500_rpm_each_cylinder_is_sampled_at_the_same_six_angles_every_24_samples() -> None:
    """150 deg per 10 ms sample against a 720 deg cycle: the pattern repeats after 24 samples
    (240 ms), in which each cylinder is sampled once at 0, 30, .., 150 deg after its firing TDC."""
    seen: dict[int, list[float]] = {c: [] for c in range(4)}
    for k in range(24):
        cyl, phase = in_expansion((150.0 * k) % 720.0)
        seen[cyl].append(phase)
    assert all(sorted(p) == [0.0, 30.0, 60.0, 90.0, 120.0, 150.0] for p in seen.values())


def plain_means(speed_rpm: float, samples: int, start: int = 0) -> list[float]:
    """Each cylinder's plain mean of the samples in its expansion strokes."""
    per: dict[int, list[float]] = {c: [] for c in range(4)}
    for k in range(start, start + samples):
        angle, torque = crank_at(k * DT_S, speed_rpm)[0]
        per[in_expansion(angle)[0]].append(torque)
    return [sum(v) / len(v) if v else math.nan for v in per.values()]


def worst_deficit(means: list[float]) -> float:
    """As the check judges it: how far a cylinder is below the others' mean, as a fraction of it."""
    others = [sum(means[o] for o in range(4) if o != c) / 3 for c in range(4)]
    return max((ref - m) / ref for ref, m in zip(others, means))


def test_plain_means_alias_so_the_check_compares_phase_bins_every_cylinder_shares() -> None:
    """A healthy engine. Plain means over 1 s at 2500 rpm (25 samples per cylinder, not a whole
    number of 24-sample periods) differ by some 14 % of the mean between cylinders; at exactly
    2000 rpm (120 deg a sample) cylinders 1 and 4 are only ever sampled near their TDC and
    120 deg after it, 2 and 3 at 60 deg: a plain mean finds them misfiring. The check, over the
    bins every cylinder shares, sets nothing at either speed."""
    assert 0.1 < max(worst_deficit(plain_means(2500.0, 100, s)) for s in range(24)) < CAL.diagnostics.misfire_max_deficit
    assert worst_deficit(plain_means(2000.0, 100)) > CAL.diagnostics.misfire_max_deficit
    for rpm in (2500.0, 2000.0, 2510.0, 3500.0):
        engine = replace(PART_LOAD, speed_rpm=rpm)
        assert run(5.0, lambda k, t: part_load(k, t, engine)).first_set_s == {}, rpm


@pytest.mark.parametrize("speed_rpm", [2500.0, 2510.0, 1250.0, 3500.0])
def test_a_misfiring_cylinder_sets_misfire_with_its_mask(speed_rpm: float) -> None:
    engine = replace(PART_LOAD, speed_rpm=speed_rpm)

    def at(k: int, t: float) -> Sample:
        return part_load(k, t, engine, bus=nominal_bus(k, crank_at(t, speed_rpm, (2,) if t >= FAULT_AT_S else ())))
    # Not before the window holds enough misfiring strokes to cross the threshold (~0.55 s), plus the debounce.
    early = FAULT_AT_S + 0.45 + CAL.diagnostics.misfire_s
    assert "MISFIRE" not in run(early, at).first_set_s
    diag = run(FAULT_AT_S + CAL.diagnostics.misfire_window_s + CAL.diagnostics.misfire_s, at)
    assert early < diag.first_set_s["MISFIRE"] <= FAULT_AT_S + 0.85
    assert diag.misfire_cylinders == 0b0100 and set(diag.first_set_s) == {"MISFIRE"}
    assert diag.fallbacks.fuel_cut_cylinders == 0b0100
    assert diag.frame_values()["MisfireCylinders"] == 4.0


def test_a_weak_cylinder_is_not_a_misfire() -> None:
    """An injector at half flow, the trim making up the rest: cylinder 3 burns 0.57 of the fuel,
    the others 1.14; its strokes still deliver torque (~0.7 below the others', not ~1.4)."""
    def at(k: int, t: float) -> Sample:
        angle = (15000.0 * t) % 720.0
        cyl, phase = in_expansion(angle)
        torque = -20.0 + (0.571 if cyl == 2 else 1.143) * stroke_torque_Nm(phase)
        return part_load(k, t, bus=nominal_bus(k, [(angle, torque)]))
    assert run(5.0, at).first_set_s == {}


def test_at_a_blind_speed_misfire_is_not_judged() -> None:
    """3000 rpm: every sample falls at a dead centre (180 deg a sample); 2000 rpm: the cylinders
    share no phase bin. Neither sees anything, either way."""
    for rpm in (3000.0, 2000.0):
        engine = replace(PART_LOAD, speed_rpm=rpm)
        diag = run(4.0, lambda k, t: part_load(k, t, engine, bus=nominal_bus(k, crank_at(t, rpm, (2,)))))
        assert diag.first_set_s == {}, rpm


# --- fallbacks: the commands -----------------------------------------------------------------


@pytest.fixture()
def ecu() -> Ecu:
    return Ecu(CAL, warm_engine=True)


def test_open_loop_fuel_holds_the_trim_at_zero_and_resets_the_pi(ecu: Ecu) -> None:
    lean = replace(PART_LOAD, lambda_=1.1)
    for _ in range(50):
        closed = ecu.step(lean, 20.0, DT_S)
    assert ecu.internals.lambda_trim > 0.05 and ecu.lambda_pi.integral > 0
    open_loop = ecu.step(lean, 20.0, DT_S, Fallbacks(open_loop_fuel=True))
    assert ecu.internals.lambda_trim == 0.0 and ecu.lambda_pi.integral == 0.0
    assert open_loop.fuel_mg[0] < closed.fuel_mg[0] / 1.04


def test_the_map_substitute_drives_the_spark_and_cam_maps(ecu: Ecu) -> None:
    sensor = ecu.step(replace(PART_LOAD, map_kPa=5.0), 20.0, DT_S)
    substitute = ecu.step(replace(PART_LOAD, map_kPa=5.0), 20.0, DT_S, Fallbacks(map_substitute_kPa=50.0))
    assert sensor.spark_deg == [30.0] * 4  # the spark map's end, 20 kPa and below
    assert substitute.spark_deg == [25.0] * 4 and substitute.cam_intake_deg == 4.0 and substitute.cam_exhaust_deg == 2.0


def test_a_fuel_cut_cylinder_gets_none_and_the_trim_expects_its_unburned_air(ecu: Ecu) -> None:
    """Cylinder 3 cut: the exhaust reads 4/3 of the firing cylinders' lambda, which is on target."""
    cut = Fallbacks(fuel_cut_cylinders=0b0100)
    for _ in range(100):
        c = ecu.step(replace(PART_LOAD, lambda_=4.0 / 3.0), 20.0, DT_S, cut)
    assert c.fuel_mg[2] == 0.0 and min(c.fuel_mg[0], c.fuel_mg[1], c.fuel_mg[3]) > 10.0
    assert abs(ecu.internals.lambda_trim) < 1e-9


def test_boost_limp_home_opens_the_wastegate_without_a_target(ecu: Ecu) -> None:
    assert ecu.step(PART_LOAD, 100.0, DT_S).wastegate_pct < 30.0
    limp = ecu.step(PART_LOAD, 100.0, DT_S, Fallbacks(boost_limp_home=True))
    assert limp.wastegate_pct == 100.0 and ecu.internals.boost_target_kPa == 0.0
    assert limp.throttle_pct == 100.0  # the driver keeps the throttle


@dataclass
class Loop:
    """Diagnostics and control laws as the ECU node runs them: the checks on this task's data and
    the laws' internals of the last task, the laws with the fallbacks from then on."""

    ecu: Ecu = field(default_factory=lambda: Ecu(CAL, warm_engine=True))
    diag: Diagnostics = field(default_factory=lambda: Diagnostics(CAL, FRAMES))
    commands: list[Commands] = field(default_factory=list)

    def run(self, seconds: float, engine: Callable[[float, Commands | None], EngineData], pedal: Callable[[float], float],
            misfiring: Callable[[float], tuple[int, ...]] = lambda t: ()) -> Loop:
        start = len(self.commands)
        for k in range(start, start + round(seconds / DT_S)):
            t = k * DT_S
            e = engine(t, self.commands[-1] if self.commands else None)
            crank = crank_at(t, e.speed_rpm, misfiring(t), load=e.map_kPa / PART_LOAD.map_kPa)
            self.diag.step(e, self.ecu.internals, nominal_bus(k, crank), DT_S)
            self.commands.append(self.ecu.step(e, pedal(t), DT_S, self.diag.fallbacks))
        return self


def test_a_stuck_lean_sensor_winds_the_trim_up_sets_lambda_stuck_and_goes_open_loop() -> None:
    loop = Loop().run(6.0, lambda t, _: replace(PART_LOAD, lambda_=1.2 if t >= 5.0 else 1.0), lambda t: 20.0)
    at = loop.diag.first_set_s["LAMBDA_STUCK"]
    assert 5.0 + CAL.diagnostics.lambda_stuck_s < at < 5.7  # the trim takes ~0.27 s to its limit
    before, after = round(at / DT_S) - 1, round(at / DT_S)
    assert loop.commands[before].fuel_mg[0] > 1.2 * loop.commands[after].fuel_mg[0]  # +25 % trim, then none
    assert loop.ecu.internals.lambda_trim == 0.0 and set(loop.diag.first_set_s) == {"LAMBDA_STUCK"}


def test_a_misfire_cuts_its_cylinders_fuel_and_nothing_else_sets() -> None:
    def lambda_measured(t: float, last: Commands | None) -> EngineData:
        # The misfiring cylinder's fuel and air go out unburned (lambda reads the mixture, 1); cut, its air.
        firing = sum(f > 0 for f in last.fuel_mg) if last else 4
        return replace(PART_LOAD, lambda_=4.0 / firing)
    loop = Loop().run(5.0, lambda_measured, lambda t: 20.0, lambda t: (1,) if t >= 2.0 else ())
    assert set(loop.diag.first_set_s) == {"MISFIRE"} and loop.diag.misfire_cylinders == 0b0010
    fuel = loop.commands[-1].fuel_mg
    assert fuel[1] == 0.0 and min(f for c, f in enumerate(fuel) if c != 1) > 10.0


def tip_in(t: float, _: Commands | None) -> EngineData:
    """Part load, pedal to 100 % at 2 s: MAP follows the throttle to ambient within 0.1 s, the turbo
    spools boost to 144 kPa (90 % of the 160 kPa target) in 2.2 s and 160 by 3 s, as measured in
    the closed loop (README); the air follows, lambda dips to 0.91 for 0.2 s (the fuel's film)."""
    if t < 2.0:
        return PART_LOAD
    boost = 100.0 + 60.0 * min((t - 2.0) / 3.0, 1.0)
    map_kPa = min(46.0 + (100.0 - 46.0) * (t - 2.0) / 0.1, boost - 0.8)
    return EngineData(2500.0, map_kPa, boost, 20.0 * map_kPa / 46.0, 0.91 if 2.1 <= t < 2.3 else 1.0, 40.0)


def test_nominal_part_load_and_a_tip_in_set_no_code() -> None:
    def part_load_pulsing(t: float, _: Commands | None) -> EngineData:  # MAP pulsates 44.6-48.6 kPa sampled
        return replace(PART_LOAD, map_kPa=46.6 + 2.0 * math.sin(2 * math.pi * 16.7 * t))
    loop = Loop().run(10.0, part_load_pulsing, lambda t: 20.0)
    assert loop.diag.first_set_s == {}
    boost_at = [tip_in(t, None).boost_kPa for t in (4.2, 5.0)]
    assert boost_at[0] == pytest.approx(144.0, abs=3.0) and boost_at[1] == 160.0
    loop = Loop().run(8.0, tip_in, lambda t: 20.0 if t < 2.0 else 100.0)
    assert loop.diag.first_set_s == {}
    assert loop.ecu.internals.boost_target_kPa == 160.0


# --- the frame and the bus view --------------------------------------------------------------


def test_the_ecu_diag_frame_carries_each_code_in_order_with_counter_and_checksum() -> None:
    m = CODEC.db.get_message_by_name("ECU_Diag")
    assert (m.frame_id, m.length, m.cycle_time, m.senders) == (0x210, 8, 10, ["ECU"])
    bits = {s.name: (s.start, s.length) for s in m.signals}
    assert [bits[signal_name(c)] for c in CODES] == [(b, 1) for b in range(8)]
    assert (bits["MisfireCylinders"], bits["DtcCount"], bits["Counter"], bits["Checksum"]) == ((8, 4), (16, 8), (52, 4), (56, 8))

    diag = Diagnostics(CAL, FRAMES)
    diag.first_set_s.update({"LAMBDA_STUCK": 5.3, "MISFIRE": 7.0, "BOOST_DEVIATION": 9.0})
    diag.misfire_cylinders = 0b1010
    data = CODEC.encode("ECU_Diag", diag.frame_values(), 7)
    d = CODEC.decode(0x210, data)
    assert d.name == "ECU_Diag" and d.counter == 7 and d.checksum_ok
    assert d.values == {**{signal_name(c): float(c in ("LAMBDA_STUCK", "MISFIRE", "BOOST_DEVIATION")) for c in CODES},
                        "MisfireCylinders": 10.0, "DtcCount": 3.0}
    assert data[0] == 0b1100_0010
    corrupted = bytes([data[0] ^ 0x01]) + data[1:]
    assert not CODEC.decode(0x210, corrupted).checksum_ok


def test_the_bus_view_counts_bad_checksums_lengths_and_counter_jumps_per_frame() -> None:
    from ecu_stub.bus.view import BusView

    view = BusView(CODEC)
    frame_id = CODEC.db.get_message_by_name("ENG_Lambda").frame_id

    def lam(counter: int) -> bytes:
        return CODEC.encode("ENG_Lambda", {"Lambda": 1.0, "AFR": 14.6, "TurboSpeed": 50000}, counter)
    for counter in (0, 1, 2):
        assert view.take(frame_id, lam(counter), 0.0) is not None
    assert view.faults == {}
    assert view.take(frame_id, lam(4), 0.1) is not None       # one lost: counted, the frame used
    bad = bytearray(lam(5))
    bad[0] ^= 0x10
    assert view.take(frame_id, bytes(bad), 0.2) is None       # bad checksum: not used
    assert view.take(frame_id, lam(6), 0.3) is not None       # any counter after a fault: no second one
    assert view.take(frame_id, lam(7)[:6], 0.4) is None       # wrong length
    assert view.faults == {"ENG_Lambda": 3} and view.frames["ENG_Lambda"] == 5 and view.last_seen["ENG_Lambda"] == 0.3


# --- the calibration file --------------------------------------------------------------------


@pytest.mark.parametrize("old, new, error", [
    ("    max_deficit: 0.8 ", "    max_deficit: lots ", r"'diagnostics\.misfire\.max_deficit': expected a number"),
    ("    band: [0.6, 1.6]", "    band: [1.6, 0.6]", r"'diagnostics\.lambda_implausible\.band': expected \[low, high\]"),
    ("firing_tdc_deg: [0, 540, 180, 360]", "firing_tdc_deg: [0, 540, 180]",
     r"'diagnostics\.misfire\.firing_tdc_deg': expected 4 angles"),
    ("    volumetric_efficiency: 0.88", "    eta_v: 0.88", r"'diagnostics\.map_model\.eta_v': unknown key"),
    ("  lambda_stuck: ", "  lambda_stuk: ", r"'diagnostics\.lambda_stuk': unknown key"),
    ("    cycles: 3 ", "    cycles: 0 ", r"'diagnostics\.engine_frame_lost\.cycles': expected a number in \[1, 1000\]"),
])
def test_diagnostics_calibration_errors_name_file_line_and_key(tmp_path: Path, old: str, new: str, error: str) -> None:
    text = CAL_FILE.read_text()
    assert old in text
    bad = tmp_path / "cal.yaml"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(ConfigError, match=r"cal\.yaml:\d+: " + error):
        Calibration.load(bad)


def test_a_calibration_without_diagnostics_is_refused(tmp_path: Path) -> None:
    text = CAL_FILE.read_text()
    bad = tmp_path / "cal.yaml"
    bad.write_text(text[:text.index("\ndiagnostics:")])
    with pytest.raises(ConfigError, match=r"cal\.yaml:\d+: '': missing key 'diagnostics'"):
        Calibration.load(bad)
