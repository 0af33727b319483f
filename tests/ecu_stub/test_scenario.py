"""Scenario files, the simulated-time clock taken from the frames, and the
verdicts (table, JUnit XML) on recorded traffic, without a bus."""

from __future__ import annotations

import json
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from ecu_stub.cli import main
from ecu_stub.bus.frames import FrameCodec
from ecu_stub.bus.recording import Recording
from ecu_stub.bus.sim_clock import SimClock
from ecu_stub.common.errors import ConfigError
from ecu_stub.ecu.dtcs import CODES as CODES_ALL
from ecu_stub.scenario.assertions import DtcNotSet, DtcSet, NoFailsafe, OverrunsBelow, Reaches, Within
from ecu_stub.scenario.judge import judge
from ecu_stub.scenario.outcome import Outcome
from ecu_stub.scenario.result import RunResult
from ecu_stub.scenario.runner import Runner
from ecu_stub.scenario.schema import Profile, Scenario
from ecu_stub.scenario.verdict import verdict_table, write_junit, write_verdict_json

ROOT = Path(__file__).resolve().parents[2]
CODEC = FrameCodec(ROOT / "configs/engine.dbc")
DEFAULT = ROOT / "configs/scenarios/tip_in_2500rpm.yaml"


def test_the_shipped_scenarios_load() -> None:
    for path in (ROOT / "configs/scenarios").glob("*.yaml"):
        s = Scenario.load(path, CODEC)
        assert s.assertions and s.duration_s > 0, path
        # Normalised, as they are printed: not configs/scenarios/../engine_can.yaml.
        assert s.initial_state == ROOT / "configs/states/engine_2500rpm_part_load.json", path
        assert (s.simulator_config, s.calibration) == (ROOT / "configs/engine_can.yaml",
                                                       ROOT / "configs/ecu/ecu_stub.yaml"), path
    s = Scenario.load(DEFAULT, CODEC)
    assert s.pedal(6.99) == 20.0 and s.pedal(7.0) == 100.0 and s.pedal(14.0) == 20.0


def test_a_scenario_starts_the_simulator_from_its_state_unless_the_user_sets_another(tmp_path: Path) -> None:
    s = Scenario.load(DEFAULT, CODEC)
    mine = "run.initial_state=/elsewhere.json"
    r = Runner.on_socketcan(s, CODEC, tmp_path, channel="vcan0", realtime_factor=1.0, hilsim=Path("hilsim"),
               simulator_settings=(mine,))
    warm = f"run.initial_state={(ROOT / 'configs/states/engine_2500rpm_part_load.json').resolve()}"
    assert r.simulator.simulator_settings() == [warm, mine]  # the last --set of a key wins


FAULTS = sorted((ROOT / "configs/scenarios/faults").glob("*.yaml"))


@pytest.mark.parametrize("path", FAULTS, ids=[p.stem for p in FAULTS])
def test_the_shipped_fault_scenarios_load_and_the_simulator_accepts_their_faults(hilsim: Path, path: Path,
                                                                                 tmp_path: Path) -> None:
    s = Scenario.load(path, CODEC)
    assert s.has_faults and s.initial_state is not None
    r = Runner.on_socketcan(s, CODEC, tmp_path, channel="vcan0", realtime_factor=1.0, hilsim=hilsim)
    assert f"can.faults_file={path.resolve()}" in r.simulator.simulator_settings()
    r.simulator.check()


def test_a_bad_fault_is_named_by_the_simulator_before_any_bus_opens(hilsim: Path, tmp_path: Path) -> None:
    text = (ROOT / "configs/scenarios/faults/lambda_stuck_lean.yaml").read_text().replace("../../", f"{ROOT}/configs/")
    path = tmp_path / "s.yaml"
    path.write_text(text.replace("signal: Lambda, kind: stuck", "signal: Lamda, kind: stuck"))
    assert "Lamda" in path.read_text()
    r = Runner.on_socketcan(Scenario.load(path, CODEC), CODEC, tmp_path / "out", channel="vcan0", realtime_factor=1.0, hilsim=hilsim)
    with pytest.raises(ConfigError, match=r"s\.yaml:\d+:\d+: 'faults\[0\]\.signal': 'Lamda' .*did you mean 'Lambda'"):
        r.run()
    assert not (tmp_path / "out").exists()


LAMBDA_STUCK = ROOT / "configs/scenarios/faults/lambda_stuck_lean.yaml"


def copied_scenario(tmp_path: Path, old: str = "", new: str = "") -> Path:
    """The lambda fault scenario and its own copy of the calibration, `old` replaced by `new` in both."""
    cal = tmp_path / "ecu.yaml"
    cal.write_text((ROOT / "configs/ecu/ecu_stub.yaml").read_text().replace(old, new))
    text = LAMBDA_STUCK.read_text().replace("../../ecu/ecu_stub.yaml", str(cal)).replace("../../", f"{ROOT}/configs/")
    path = tmp_path / "s.yaml"
    path.write_text(text.replace(old, new))
    return path


def test_scenario_check_reads_what_a_run_reads_without_socketcan(hilsim: Path, tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenario", str(DEFAULT), "--check", "--hilsim", str(hilsim), "--out", str(tmp_path / "out")]) == 0
    assert capsys.readouterr().out == (f"ecu-stub: scenario OK: {DEFAULT} (calibration "
                                       f"{ROOT}/configs/ecu/ecu_stub.yaml, simulator config "
                                       f"{ROOT}/configs/engine_can.yaml)\n")
    assert not (tmp_path / "out").exists()  # a check writes nothing
    path = copied_scenario(tmp_path)  # with faults, which the simulator checks
    assert main(["scenario", str(path), "--check", "--hilsim", str(hilsim)]) == 0
    assert capsys.readouterr().out.startswith(f"ecu-stub: scenario OK: {path} (calibration {tmp_path / 'ecu.yaml'}")


@pytest.mark.parametrize("old, new, error", [
    ("signal: Lambda, kind: stuck", "signal: Lamda, kind: stuck",
     r"s\.yaml:\d+:\d+: 'faults\[0\]\.signal': 'Lamda' .*did you mean 'Lambda'"),
    ("  offset_deg: 0.0", "  ofset_deg: 0.0",
     r"ecu\.yaml:\d+: 'spark\.ofset_deg': unknown key.*did you mean 'offset_deg'"),
    ("duration_s: 2.0", "duration_s: -2.0", r"s\.yaml:\d+: 'duration_s': expected a number"),
], ids=["fault", "calibration", "scenario"])
def test_scenario_check_refuses_a_bad_fault_calibration_or_scenario(hilsim: Path, tmp_path: Path, old: str, new: str,
                                                                   error: str,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    path = copied_scenario(tmp_path, old, new)
    assert main(["scenario", str(path), "--check", "--hilsim", str(hilsim)]) == 2
    assert re.match("ecu-stub: .*" + error, capsys.readouterr().err)


def test_scenario_check_refuses_a_bad_simulator_setting(hilsim: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenario", str(DEFAULT), "--check", "--hilsim", str(hilsim),
                 "--sim-set", "executive.coupling=loose"]) == 2
    assert "'executive.coupling'" in capsys.readouterr().err


def test_ecu_check_takes_the_calibration_and_the_dbc_without_socketcan(tmp_path: Path,
                                                                       capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ecu", "--check"]) == 0
    assert capsys.readouterr().out == (f"ecu-stub: ECU OK: calibration {ROOT}/configs/ecu/ecu_stub.yaml, "
                                       f"frames of {ROOT}/configs/engine.dbc\n")
    bad = tmp_path / "cal.yaml"
    bad.write_text((ROOT / "configs/ecu/ecu_stub.yaml").read_text().replace("  cylinders: 4", "  cylindrs: 4"))
    assert main(["ecu", "--check", "--calibration", str(bad)]) == 2
    assert re.match(rf"ecu-stub: {bad}:\d+: 'engine\.cylindrs': unknown key", capsys.readouterr().err)


def test_a_scenario_refused_for_want_of_socketcan_leaves_no_folder(hilsim: Path, tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    if os.path.exists("/proc/net/can"):
        pytest.skip("this kernel has SocketCAN")
    out = tmp_path / "new/run"
    assert main(["scenario", str(DEFAULT), "--hilsim", str(hilsim), "--out", str(out)]) == 3
    assert "this kernel has no SocketCAN" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "mine").mkdir()  # a folder that was there stays
    assert main(["scenario", str(DEFAULT), "--hilsim", str(hilsim), "--out", str(tmp_path / "mine")]) == 3
    assert (tmp_path / "mine").is_dir()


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
    assert any(w in str(e.value) for w in ("no signal 'Lamda' in the DBC's frames; did you mean 'Lambda'?",
                                           "must not decrease", "low <= high", "'duration'",
                                           "'initial_state': no state file"))


@pytest.mark.parametrize("assertion, error", [
    ("{name: stuck, dtc: LAMBDA_STUK, from_s: 5.0, set_within_s: 0.5}",
     r"'assertions\[7\]\.dtc': no DTC 'LAMBDA_STUK'; did you mean 'LAMBDA_STUCK'\? \(the codes: LAMBDA_IMPLAUSIBLE, "),
    ("{name: none, dtc_not_set: [MISFIRE, BOOST_DEVIATON], from_s: 0.0, to_s: 20.0}",
     r"'assertions\[7\]\.dtc_not_set': no DTC 'BOOST_DEVIATON'; did you mean 'BOOST_DEVIATION'\?"),
    ("{name: none, dtc_not_set: all, from_s: 0.0, to_s: 20.0}",
     r"'assertions\[7\]\.dtc_not_set': expected any or a list of DTCs, got 'all'"),
    ("{name: stuck, dtc: LAMBDA_STUCK, from_s: 5.0}", r"'assertions\[7\]': missing key 'set_within_s'"),
    ("{name: stuck, dtc: LAMBDA_STUCK, from_s: 5.0, set_within_s: 0.5, to_s: 6.0}",
     r"'assertions\[7\]\.to_s': unknown key"),
    ("{name: none, dtc_not_set: any, from_s: 3.0, to_s: 2.0}", r"'assertions\[7\]\.to_s': must be after from_s"),
])
def test_dtc_assertion_errors_name_file_line_and_key(tmp_path: Path, assertion: str, error: str) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(DEFAULT.read_text().replace("../", f"{ROOT}/configs/") + f"  - {assertion}\n")
    appended = len(Scenario.load(DEFAULT, CODEC).assertions)  # the index of the one added
    with pytest.raises(ConfigError, match=r"s\.yaml:\d+: " + error.replace(r"\[7\]", rf"\[{appended}\]")):
        Scenario.load(path, CODEC)


def test_dtc_assertions_load_with_their_codes(tmp_path: Path) -> None:
    items = ["{name: stuck, dtc: LAMBDA_STUCK, from_s: 5.0, set_within_s: 0.5}",
             "{name: clean, dtc_not_set: any, from_s: 0.0, to_s: 20.0}",
             "{name: no misfire, dtc_not_set: [MISFIRE, BOOST_DEVIATION], from_s: 1.0, to_s: 2.0}"]
    path = tmp_path / "s.yaml"
    path.write_text(DEFAULT.read_text().replace("../", f"{ROOT}/configs/") + "".join(f"  - {i}\n" for i in items))
    a = Scenario.load(path, CODEC).assertions[-3:]
    assert (a[0].kind, a[0].code, a[0].from_s, a[0].to_s) == ("dtc", "LAMBDA_STUCK", 5.0, 5.5)
    assert (a[1].kind, a[1].codes) == ("dtc_not_set", CODES_ALL)
    assert (a[2].codes, a[2].from_s, a[2].to_s) == (("MISFIRE", "BOOST_DEVIATION"), 1.0, 2.0)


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
    clock.raw_frame(*frame("ENG_Status", {"SimTime": 0.1, "OverrunCount": 0, "FailsafeActive": 0, "FaultActive": 0}))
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
    within = Within("lambda", "Lambda", 0.2, 0.9, 0.98, 1.02)
    reaches = Reaches("lean", "Lambda", from_s=0.0, to_s=0.9, value=1.01)
    outcomes = {o.name: o for o in judge(result([within, reaches], lam), with_ecu=True)}
    assert not outcomes["lambda"].passed
    assert "left [0.98, 1.02] at t = 0.500 s (0.95)" in outcomes["lambda"].detail
    assert not outcomes["lean"].passed and "did not reach 1.01 by 0.9 s (highest 1 at" in outcomes["lean"].detail
    assert outcomes["simulator run"].passed and outcomes["ECU watchdog"].passed
    ok = {o.name: o for o in judge(result([within], [1.0] * 100), with_ecu=True)}
    assert ok["lambda"].passed


def test_each_outcome_carries_the_value_that_decided_it_into_verdict_json(tmp_path: Path) -> None:
    lam = [1.0] * 50 + [1.015, 0.99] + [1.0] * 48
    within = Within("lambda", "Lambda", 0.2, 0.9, 0.98, 1.02)
    reaches = Reaches("lean", "Lambda", from_s=0.0, to_s=0.9, value=1.01)
    deadlines = OverrunsBelow("deadlines", max_fraction=0.01)
    r = result([within, reaches, deadlines], lam)
    r.outcomes = judge(r, with_ecu=True)
    values = {o.name: o.value for o in r.outcomes}
    # Nearest the band's edge (1.015 is 0.005 from 1.02, 0.99 is 0.01 from 0.98); the highest; the fraction.
    assert values == {"simulator run": 20000, "ECU watchdog": 0, "lambda": 1.015, "lean": 1.015, "deadlines": 0.001}
    write_verdict_json(r, tmp_path / "verdict.json")
    verdict = json.loads((tmp_path / "verdict.json").read_text())
    assert verdict["passed"] and [Outcome(**o) for o in verdict["outcomes"]] == r.outcomes
    failing = result([within], [1.0] * 50 + [0.95, 0.97] + [1.0] * 48)
    (o,) = judge(failing, with_ecu=False)[1:]
    assert not o.passed and o.value == 0.95  # the farthest outside


def test_the_run_itself_fails_on_an_early_end_a_watchdog_trip_or_a_failsafe() -> None:
    failsafe = {"end": "stopped", "steps_done": 400, "sim_time_s": 0.02, "end_reason": "signal",
                "workers": [{"overruns": 0}],
                "can": {"receive": [{"frame": "ECU_Fuel", "failsafe_entries": 1, "first_fault": "timeout",
                                     "first_failsafe_s": 0.06}]}}
    r = result([NoFailsafe("fs")], [1.0] * 3, failsafe, rc=-9, trips=[0.01])
    o = {x.name: x for x in judge(r, with_ecu=True)}
    assert not o["simulator run"].passed and "simulator ended early: exit code -9, stopped (signal) at t = 0.020 s" in o["simulator run"].detail
    assert not o["ECU watchdog"].passed and "tripped at t = 0.010 s" in o["ECU watchdog"].detail
    assert not o["fs"].passed and "fail-safe engaged: ECU_Fuel timeout at t = 0.060 s" in o["fs"].detail
    r.outcomes = list(o.values())
    assert not r.passed and "Verdict: FAIL" in verdict_table(r)


def test_deadlines_are_judged_except_under_an_emulator(tmp_path: Path) -> None:
    a = OverrunsBelow("deadlines", max_fraction=0.0005)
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
    from ecu_stub.scenario.recording import INTERNALS, decode_recording, units

    lam = {"AFR": 14.6, "TurboSpeed": 50000}
    raw = [frame("ENG_Speed", {"EngineSpeed": 2500, "CrankAngle": 0}),
           frame("ENG_Lambda", {"Lambda": 1.05, **lam}),
           (0x103, b"\x00" * 8),  # bad checksum: ignored
           frame("ENG_Lambda", {"Lambda": 0.98, **lam}, 1)]
    rec = decode_recording(CODEC, raw, [(0.0, 2, [160.0, 300.0, 20.0, 0.01, 5.0, 0.0, 45.0]),
                                        (0.01, 4, [160.0, 310.0, 21.0, 0.02, 5.0, 1.0, 46.0])])
    assert rec.column("t") == [0.0, 0.01]
    assert rec.column("EngineSpeed") == [2500.0, 2500.0]
    assert rec.column("Lambda") == pytest.approx([1.05, 0.98])
    assert rec.column("ecu.air") == [300.0, 310.0] and rec.column("ecu.safe_state") == [0.0, 1.0]
    assert rec.column("ecu.map_model") == [45.0, 46.0]
    assert rec.columns[-len(INTERNALS):] == list(INTERNALS)
    assert units(CODEC)["Lambda"] == "1" and units(CODEC)["ecu.boost_target"] == "kPa"


def diag_result(assertions: list[Assertion], set_at: dict[str, float], misfire_mask: int = 0, rows: int = 1000,
                first_row: int = 0) -> RunResult:
    """A run whose recording holds ECU_Diag from `first_row` on (10 ms rows), each code's bit from its time."""
    from ecu_stub.ecu.dtcs import CODES, signal_name

    r = result(assertions, [])
    cols = ["t", *(signal_name(c) for c in CODES), "MisfireCylinders", "DtcCount"]
    nan = float("nan")
    r.recording = Recording(cols, [[k * 0.01, *((float(k * 0.01 >= set_at[c] - 1e-9) if c in set_at else 0.0)
                                                 if k >= first_row else nan for c in CODES),
                                    float(misfire_mask) if k >= first_row else nan,
                                    float(sum(k * 0.01 >= t - 1e-9 for t in set_at.values())) if k >= first_row else nan]
                                   for k in range(rows)])
    return r


def test_a_dtc_assertion_passes_when_the_code_sets_in_its_window_and_says_when() -> None:
    stuck = DtcSet("stuck", "LAMBDA_STUCK", from_s=5.0, to_s=5.5)
    misfire = DtcSet("misfire", "MISFIRE", from_s=2.0, to_s=3.0)
    o = {x.name: x for x in judge(diag_result([stuck, misfire], {"LAMBDA_STUCK": 5.32, "MISFIRE": 2.55}, 0b0100),
                                  with_ecu=True)}
    assert o["stuck"].passed and o["stuck"].detail == "LAMBDA_STUCK set at t = 5.320 s, 0.320 s after 5 s (limit 0.5 s)"
    assert o["misfire"].passed and "MISFIRE set at t = 2.550 s (cylinders 3)" in o["misfire"].detail

    late = judge(diag_result([stuck], {"LAMBDA_STUCK": 5.61}), True)[-1]
    early = judge(diag_result([stuck], {"LAMBDA_STUCK": 4.0}), True)[-1]
    assert not late.passed and late.detail == "LAMBDA_STUCK set at t = 5.610 s, 0.610 s after 5 s (limit 0.5 s)"
    assert not early.passed and early.detail == "LAMBDA_STUCK set at t = 4.000 s, before 5 s"
    never = judge(diag_result([stuck], {}), True)[-1]
    assert not never.passed and never.detail == "LAMBDA_STUCK not set (ECU_Diag recorded to t = 9.990 s)"


def test_a_dtc_not_set_assertion_names_each_code_set_in_its_window() -> None:
    clean = DtcNotSet("clean", from_s=0.0, to_s=5.0, codes=CODES_ALL)
    two = DtcNotSet("two", from_s=0.0, to_s=9.0, codes=("MISFIRE", "BOOST_DEVIATION"))
    r = diag_result([clean, two], {"BOOST_DEVIATION": 6.2, "ENGINE_FRAME_LOST": 8.0})
    o = {x.name: x for x in judge(r, with_ecu=True)}
    assert o["clean"].passed and o["clean"].detail == "not set from 0 to 5 s: any DTC"
    assert not o["two"].passed and o["two"].detail == "BOOST_DEVIATION set at t = 6.200 s"
    # A code set before the window is still set in it (latched): it fails, saying when it was set.
    later = DtcNotSet("later", from_s=8.5, to_s=9.0, codes=CODES_ALL)
    assert judge(diag_result([later], {"BOOST_DEVIATION": 6.2, "ENGINE_FRAME_LOST": 8.0}), True)[-1].detail == \
        "BOOST_DEVIATION set at t = 6.200 s; ENGINE_FRAME_LOST set at t = 8.000 s"


def test_a_code_set_after_the_engine_frames_stopped_is_the_runs_end_not_a_fault() -> None:
    """A paced ECU goes on after the simulator's last tick: its rows keep the last time, and the
    engine frames' silence sets ENGINE_FRAME_LOST there."""
    clean = DtcNotSet("clean", from_s=0.0, to_s=20.0, codes=CODES_ALL)
    r = diag_result([clean], {"ENGINE_FRAME_LOST": 9.99}, rows=1000)
    r.recording.rows += [[9.99, *r.recording.rows[-1][1:]] for _ in range(5)]  # the same time: after the end
    for row in r.recording.rows[-5:]:
        row[1 + CODES_ALL.index("ENGINE_FRAME_LOST")] = 1.0
    r.recording.rows[-6][1 + CODES_ALL.index("ENGINE_FRAME_LOST")] = 0.0  # the last tick's own row: not set yet
    assert judge(r, True)[-1].passed
    r.recording.rows[-6][1 + CODES_ALL.index("ENGINE_FRAME_LOST")] = 1.0  # set at the last tick: judged
    assert judge(r, True)[-1].detail == "ENGINE_FRAME_LOST set at t = 9.990 s"


def test_dtc_assertions_fail_without_ecu_diag_frames() -> None:
    """A controller of one's own need not send ECU_Diag: then there is nothing to judge."""
    clean = DtcNotSet("clean", from_s=0.0, to_s=5.0, codes=CODES_ALL)
    stuck = DtcSet("stuck", "LAMBDA_STUCK", from_s=5.0, to_s=5.5)
    for a in (clean, stuck):
        o = judge(diag_result([a], {}, first_row=1000), True)[-1]
        assert not o.passed and o.detail == "no ECU_Diag frame recorded (the stub ECU, or a controller that sends it)"
    o = judge(diag_result([clean], {}, first_row=600), True)[-1]
    assert not o.passed and o.detail == "no ECU_Diag frame recorded between 0 s and 5 s"
