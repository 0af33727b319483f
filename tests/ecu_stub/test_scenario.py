"""Scenario files, the simulated-time clock taken from the frames, and the
verdicts (table, JUnit XML) on recorded traffic, without a bus."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from ecu_stub.frames import FrameCodec
from ecu_stub.scenario import (Assertion, Profile, Recording, Runner, RunResult, Scenario, SimClock, judge,
                               verdict_table, write_junit)
from ecu_stub.yaml_file import ConfigError

ROOT = Path(__file__).resolve().parents[2]
CODEC = FrameCodec(ROOT / "configs/engine.dbc")
DEFAULT = ROOT / "configs/scenarios/tip_in_2500rpm.yaml"


def test_the_shipped_scenarios_load() -> None:
    for path in (ROOT / "configs/scenarios").glob("*.yaml"):
        s = Scenario.load(path, CODEC)
        assert s.assertions and s.duration_s > 0, path
        assert s.initial_state == ROOT / "configs/scenarios/../states/engine_2500rpm_part_load.json", path
    s = Scenario.load(DEFAULT, CODEC)
    assert s.pedal(6.99) == 20.0 and s.pedal(7.0) == 100.0 and s.pedal(14.0) == 20.0


def test_a_scenario_starts_the_simulator_from_its_state_unless_the_user_sets_another(tmp_path: Path) -> None:
    s = Scenario.load(DEFAULT, CODEC)
    mine = "run.initial_state=/elsewhere.json"
    r = Runner(s, CODEC, tmp_path, channel="vcan0", realtime_factor=1.0, hilsim=Path("hilsim"),
               simulator_settings=(mine,))
    warm = f"run.initial_state={(ROOT / 'configs/states/engine_2500rpm_part_load.json').resolve()}"
    assert r.simulator_settings() == [warm, mine]  # the last --set of a key wins


def test_a_profile_steps_and_ramps() -> None:
    p = Profile((0.0, 1.0, 1.0, 3.0), (0.0, 0.0, 10.0, 30.0))
    assert p(-1) == 0.0 and p(0.5) == 0.0 and p(1.0) == 10.0 and p(2.0) == 20.0 and p(9.0) == 30.0


@pytest.mark.parametrize("old, new", [
    ("    signal: Lambda\n", "    signal: Lamda\n", ),
    ("  speed_rpm: [[0, 2500]]", "  speed_rpm: [[5, 2500], [1, 2000]]"),
    ("    within: [0.98, 1.02]\n    from_s: 5.0", "    within: [1.02, 0.98]\n    from_s: 5.0"),
    ("duration_s: 20.0", "duration: 20.0"),
    ("states/engine_2500rpm_part_load.json", "states/engine_cold.json"),
])
def test_scenario_errors_name_file_line_and_key(tmp_path: Path, old: str, new: str) -> None:
    text = DEFAULT.read_text().replace("../", f"{ROOT}/configs/")
    assert old in text
    path = tmp_path / "s.yaml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(ConfigError, match=r"s\.yaml:\d+: '") as e:
        Scenario.load(path, CODEC)
    assert any(w in str(e.value) for w in ("no signal 'Lamda'", "must not decrease", "low < high", "'duration'",
                                           "'initial_state': no state file"))


def frame(name: str, values: dict[str, float], counter: int = 0) -> tuple[int, bytes]:
    return CODEC.db.get_message_by_name(name).frame_id, CODEC.encode(name, values, counter)


def test_the_clock_counts_engine_frames_and_resyncs_on_the_status_frame() -> None:
    clock = SimClock(CODEC)
    speed = frame("ENG_Speed", {"EngineSpeed": 2500, "CrankAngle": 0})
    assert not clock.started
    clock.raw_frame(*speed)
    assert clock.started and clock.t_s == 0.0
    for _ in range(5):
        clock.raw_frame(*speed)
    assert clock.t_s == pytest.approx(0.05)
    # A status frame says 0.1 s (frames were lost): the clock follows it.
    clock.raw_frame(*frame("ENG_Status", {"SimTime": 0.1, "OverrunCount": 0, "FailsafeActive": 0}))
    clock.raw_frame(*speed)
    assert clock.t_s == pytest.approx(0.11)


def result(assertions: list[Assertion], lambdas: list[float], report: dict | None = None, rc: int = 0,
           trips: list[float] | None = None) -> RunResult:
    s = Scenario.load(DEFAULT, CODEC)
    s = Scenario(s.file, s.name, s.simulator_config, s.calibration, 1.0, s.pedal, s.speed, s.load_torque, assertions)
    rec = Recording(["t", "Lambda"], [[i * 0.01, v] for i, v in enumerate(lambdas)])
    rep = report or {"end": "completed", "steps_done": 20000, "sim_time_s": 1.0, "end_reason": "",
                     "workers": [{"overruns": 10}, {"overruns": 30}],
                     "can": {"receive": [{"frame": "ECU_Fuel", "failsafe_entries": 0, "first_fault": "none",
                                          "first_failsafe_s": -1}]}}
    return RunResult(s, rec, rep, rc, [], trips or [])


def test_within_and_reaches_pass_and_fail_with_the_time_and_value() -> None:
    lam = [1.0] * 50 + [0.95] + [1.0] * 49
    within = Assertion("lambda", "within", "Lambda", 0.98, 1.02, 0.2, 0.9)
    reaches = Assertion("lean", "reaches", "Lambda", from_s=0.0, to_s=0.9, value=1.01)
    outcomes = {o.name: o for o in judge(result([within, reaches], lam), with_ecu=True)}
    assert not outcomes["lambda"].passed
    assert "left [0.98, 1.02] at t = 0.500 s (0.95)" in outcomes["lambda"].detail
    assert not outcomes["lean"].passed and "did not reach 1.01 by 0.9 s (highest 1 at" in outcomes["lean"].detail
    assert outcomes["simulator run"].passed and outcomes["ECU watchdog"].passed
    ok = {o.name: o for o in judge(result([within], [1.0] * 100), with_ecu=True)}
    assert ok["lambda"].passed


def test_the_run_itself_fails_on_an_early_end_a_watchdog_trip_or_a_failsafe() -> None:
    failsafe = {"end": "stopped", "steps_done": 400, "sim_time_s": 0.02, "end_reason": "signal",
                "workers": [{"overruns": 0}],
                "can": {"receive": [{"frame": "ECU_Fuel", "failsafe_entries": 1, "first_fault": "timeout",
                                     "first_failsafe_s": 0.06}]}}
    r = result([Assertion("fs", "no_failsafe")], [1.0] * 3, failsafe, rc=-9, trips=[0.01])
    o = {x.name: x for x in judge(r, with_ecu=True)}
    assert not o["simulator run"].passed and "simulator ended early: exit code -9, stopped (signal) at t = 0.020 s" in o["simulator run"].detail
    assert not o["ECU watchdog"].passed and "tripped at t = 0.010 s" in o["ECU watchdog"].detail
    assert not o["fs"].passed and "fail-safe engaged: ECU_Fuel timeout at t = 0.060 s" in o["fs"].detail
    r.outcomes = list(o.values())
    assert not r.passed and "Verdict: FAIL" in verdict_table(r)


def test_deadlines_are_judged_except_under_an_emulator(tmp_path: Path) -> None:
    a = Assertion("deadlines", "overruns_below", max_fraction=0.0005)
    r = result([a], [1.0] * 10)
    r.outcomes = judge(r, with_ecu=False)
    assert not r.passed and "40 overruns in 40000 worker steps (0.10%, limit 0.05%)" in r.outcomes[-1].detail
    r.outcomes = judge(r, with_ecu=False, emulated=True)
    assert r.passed and not r.outcomes[-1].judged
    assert "SKIP  deadlines" in verdict_table(r) and "1 not judged" in verdict_table(r)
    write_junit(r, tmp_path / "junit.xml")
    suite = ET.parse(tmp_path / "junit.xml").getroot().find("testsuite")
    assert suite is not None and suite.get("failures") == "0" and suite.get("skipped") == "1"
    r.outcomes = judge(r, with_ecu=False)
    write_junit(r, tmp_path / "junit.xml")
    failed = ET.parse(tmp_path / "junit.xml").getroot().find("testsuite/testcase[@name='deadlines']/failure")
    assert failed is not None and "limit 0.05%" in failed.get("message", "")


def test_the_recording_decodes_the_raw_frames_up_to_each_tick() -> None:
    from ecu_stub.scenario import INTERNALS, decode_recording, units

    lam = {"AFR": 14.6, "TurboSpeed": 50000}
    raw = [frame("ENG_Speed", {"EngineSpeed": 2500, "CrankAngle": 0}),
           frame("ENG_Lambda", {"Lambda": 1.05, **lam}),
           (0x103, b"\x00" * 8),  # bad checksum: ignored
           frame("ENG_Lambda", {"Lambda": 0.98, **lam}, 1)]
    rec = decode_recording(CODEC, raw, [(0.0, 2, [160.0, 300.0, 20.0, 0.01, 5.0, 0.0]),
                                        (0.01, 4, [160.0, 310.0, 21.0, 0.02, 5.0, 1.0])])
    assert rec.column("t") == [0.0, 0.01]
    assert rec.column("EngineSpeed") == [2500.0, 2500.0]
    assert rec.column("Lambda") == pytest.approx([1.05, 0.98])
    assert rec.column("ecu.air") == [300.0, 310.0] and rec.column("ecu.safe_state") == [0.0, 1.0]
    assert rec.columns[-len(INTERNALS):] == list(INTERNALS)
    assert units(CODEC)["Lambda"] == "1" and units(CODEC)["ecu.boost_target"] == "kPa"
