"""run.mf4, bus.blf, bus.asc and report.html, read back with the readers users
have: asammdf, python-can's BLFReader and ASCReader, headless Chromium. The
bus here is a stand-in (frames encoded with the DBC, beside the guest's real
capture in tests/guest/test_closed_loop_guest.py and the simulator's own log
of its bus in tests/guest/test_can_bridge_guest.py); the simulator's files
are real runs."""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import can
import numpy as np
import pytest
from asammdf import MDF

from ecu_stub.files.bus_files import read_bus, write_bus_files
from ecu_stub.files.lcm_log import channel_table, lcm_types, read_log
from ecu_stub.cli import main
from ecu_stub.bus.frames import FrameCodec
from ecu_stub.common.run_folder import load_trace, split_column
from ecu_stub.bus.recording import Recording
from ecu_stub.scenario.outcome import Outcome
from ecu_stub.scenario.result import RunResult
from ecu_stub.scenario.schema import Scenario
from ecu_stub.scenario.files import write_scenario_files

ROOT = Path(__file__).resolve().parents[2]
DBC = ROOT / "configs/engine.dbc"
CODEC = FrameCodec(DBC)
BUS = "hcamp1"  # a campaign run's: BLF keeps it as channel 1
Render = Callable[[Path], tuple[np.ndarray, str]]  # the fixture in tests/conftest.py


@pytest.fixture()
def engine_folder(engine_run: Path, tmp_path: Path) -> Path:
    folder = tmp_path / "engine"
    shutil.copytree(engine_run, folder)
    return folder


def test_run_mf4_holds_every_output_with_its_unit_partition_and_samples(engine_folder: Path) -> None:
    assert main(["mdf", str(engine_folder)]) == 0
    trace = load_trace(engine_folder)
    with MDF(engine_folder / "run.mf4") as mdf:
        assert mdf.version >= "4.10"
        for i, column in enumerate(trace.columns):
            label, unit = split_column(column)
            partition, port = label.split("/", 1)
            s = mdf.get(port)
            assert s.unit == unit, column
            assert f"partition {partition}" in s.comment and port in s.comment, s.comment
            assert np.array_equal(s.samples, trace.values[:, i]), column  # %.17g in the CSV: exact
            assert np.array_equal(s.timestamps, trace.time_s), column
        names = {name for name in mdf.channels_db if name != "time"}
        assert names >= {split_column(c)[0].split("/", 1)[1] for c in trace.columns}


def step_timing(folder: Path) -> list[dict[str, str]]:
    with (folder / "step_timing.csv").open() as f:
        return list(csv.DictReader(f))


def test_run_mf4_holds_each_workers_step_timing_and_the_wall_clock(two_lags_realtime_run: Path,
                                                                   tmp_path: Path) -> None:
    folder = tmp_path / "run"
    shutil.copytree(two_lags_realtime_run, folder)
    assert main(["mdf", str(folder)]) == 0
    rows = step_timing(folder)
    with MDF(folder / "run.mf4") as mdf:
        for what in ("wake_latency", "execution", "turnaround"):  # real time: releases, deadlines
            s = mdf.get(f"w0.{what}")
            assert s.unit == "us" and "worker 0" in s.comment
            assert s.samples == pytest.approx([float(r[f"w0 {what} [us]"]) for r in rows])
            assert s.timestamps == pytest.approx([int(r["step"]) * 1e-3 for r in rows])  # configs/two_lags.yaml
        wall = mdf.get("wall_time")
        assert wall.unit == "s" and len(wall.samples) == len(rows) and wall.samples[0] == 0.0
        assert np.all(np.diff(wall.samples) >= 0) and np.all(np.diff(wall.timestamps) > 0)
        # A paced run took wall time (how much is this machine's pace: printed, not judged).
        assert wall.samples[-1] > 0
        print(f"wall {wall.samples[-1]:.3f} s for {wall.timestamps[-1] - wall.timestamps[0]:.3f} s simulated")


def test_as_fast_as_possible_only_execution_is_measured(engine_folder: Path) -> None:
    main(["mdf", str(engine_folder)])
    rows = step_timing(engine_folder)
    with MDF(engine_folder / "run.mf4") as mdf:
        for w in (0, 1):
            s = mdf.get(f"w{w}.execution")
            assert s.samples == pytest.approx([float(r[f"w{w} execution [us]"]) for r in rows])
            assert s.timestamps == pytest.approx([int(r["step"]) * 50e-6 for r in rows])
        assert "w0.wake_latency" not in mdf.channels_db and "w0.turnaround" not in mdf.channels_db


def test_a_folder_without_timing_or_log_gets_its_outputs(engine_folder: Path) -> None:
    (engine_folder / "step_timing.csv").unlink()
    (engine_folder / "run.lcmlog").unlink()
    assert main(["mdf", str(engine_folder)]) == 0
    with MDF(engine_folder / "run.mf4") as mdf:
        assert "airpath.p_im" in mdf.channels_db
        assert "w0.execution" not in mdf.channels_db and "wall_time" not in mdf.channels_db


def test_a_trace_of_ports_alone_is_one_group_of_channels_by_port(hilsim: Path, tmp_path: Path) -> None:
    """hilsim simulate names its columns as the FMU names its variables (trace.column_names: port_unit)."""
    ball = Path(os.environ.get("HILSIM_BUILD_DIR", ROOT / "build")) / "tests/fmus/fmi3/BouncingBall.fmu"
    subprocess.run([hilsim, "simulate", ball, "--duration", "0.1", "--out", tmp_path], check=True, capture_output=True)
    assert main(["mdf", str(tmp_path)]) == 0
    with MDF(tmp_path / "run.mf4") as mdf:
        groups = [g.channel_group.acq_name for g in mdf.groups]
        assert groups[0] == "outputs" and not any(g.startswith("partition") for g in groups), groups
        assert {"BouncingBall.h", "BouncingBall.v"} <= set(mdf.channels_db)


def test_a_bad_step_timing_table_is_named_and_leaves_no_file(engine_folder: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    path = engine_folder / "step_timing.csv"
    path.write_text(path.read_text().replace("w1 execution [us]", "w1 exec [us]"))
    assert main(["mdf", str(engine_folder)]) == 2
    assert f"{path}:1: expected the columns step, w0 execution [us], w1 execution [us]; missing w1 execution [us]" \
        in capsys.readouterr().err
    assert not list(engine_folder.glob("run*.mf4"))


def stand_in_bus(n_cycles: int = 50) -> tuple[list[can.Message], list[float]]:
    """A closed loop's bus, 10 ms cycles: ENG_Speed, ENG_Status with the
    simulated time, ENG_Intake with a MAP that changes each cycle, an ECU frame."""
    frames, map_kpa = [], []
    for k in range(n_cycles):
        t = 1.8e9 + 0.01 * k  # wall clock [s since the epoch]
        mapk = 40.0 + 0.5 * k
        map_kpa.append(mapk)
        for i, (name, values) in enumerate((
                ("ENG_Speed", {"EngineSpeed": 2500, "CrankAngle": 0}),
                ("ENG_Status", {"SimTime": 0.01 * k, "OverrunCount": 0, "FailsafeFlags": 0}),
                ("ENG_Intake", {"MAP": mapk, "IntakeTemp": 300.0, "BoostPressure": 100.0, "Throttle": 12.0}),
                ("ECU_Airpath", {"ThrottleCmd": 12.0, "WastegateCmd": 100.0, "CamIntakeCmd": 0.0,
                                 "CamExhaustCmd": 0.0}))):
            m = CODEC.db.get_message_by_name(name)
            values = {s.name: values.get(s.name, 0) for s in m.signals if s.name in CODEC.payload_signals(name)}
            frames.append(can.Message(timestamp=t + 1e-4 * i, arbitration_id=m.frame_id, is_extended_id=False,
                                      data=CODEC.encode(name, values, k), channel=BUS))
    return frames, map_kpa


def scenario_folder(engine_run: Path, tmp_path: Path, frames: list[can.Message]) -> Path:
    """A scenario folder: the engine run as its sim/ (on the bus BUS, as a CAN run says), the bus files."""
    folder = tmp_path / "scenario"
    shutil.copytree(engine_run, folder / "sim")
    report = json.loads((folder / "sim/report.json").read_text())
    (folder / "sim/report.json").write_text(json.dumps({**report, "can": {"interface": BUS}}))
    write_bus_files(frames, folder)
    return folder


def test_bus_blf_and_asc_give_back_every_frame(engine_run: Path, tmp_path: Path) -> None:
    frames, _ = stand_in_bus()
    folder = scenario_folder(engine_run, tmp_path, frames)
    with can.BLFReader(folder / "bus.blf") as r:
        blf = list(r)
    with can.ASCReader(folder / "bus.asc") as r:
        asc = list(r)
    for read in (blf, asc):
        assert [(m.arbitration_id, bytes(m.data)) for m in read] == [(m.arbitration_id, bytes(m.data)) for m in frames]
    # BLF keeps the absolute receive time; ASC its offsets from the first frame.
    assert [m.timestamp for m in blf] == pytest.approx([m.timestamp for m in frames], abs=1e-6)
    assert [m.timestamp - asc[0].timestamp for m in asc] == pytest.approx(
        [m.timestamp - frames[0].timestamp for m in frames], abs=1e-5)


def test_bus_logging_in_run_mf4_decodes_with_the_dbc(engine_run: Path, tmp_path: Path) -> None:
    frames, map_kpa = stand_in_bus()
    folder = scenario_folder(engine_run, tmp_path, frames)
    assert main(["mdf", str(folder)]) == 0
    with MDF(folder / "run.mf4") as mdf:
        raw = mdf.get("CAN_DataFrame")
        assert len(raw.samples) == len(frames) and raw.source.name == BUS
        # The time base is the simulated time the frames tell (ENG_Status), not the wall clock:
        # every frame of cycle k at 10 k ms.
        assert raw.timestamps == pytest.approx([0.01 * (i // 4) for i in range(len(frames))])
        # The simulator's own channels are in the same file.
        assert "airpath.p_im" in mdf.channels_db and "w0.execution" in mdf.channels_db
        decoded = mdf.extract_bus_logging({"CAN": [(str(DBC), 0)]})
    with decoded:
        intake = decoded.get("MAP")
        assert intake.samples == pytest.approx(map_kpa, abs=0.005)  # the DBC's 0.01 kPa resolution
        assert intake.timestamps == pytest.approx([0.01 * k for k in range(len(map_kpa))])


def test_a_dbc_that_is_none_or_missing_is_named_and_leaves_no_file(engine_run: Path, tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """As a missing or malformed scenario or calibration: exit 2, the file named with what was expected."""
    folder = scenario_folder(engine_run, tmp_path, stand_in_bus(5)[0])
    readme = ROOT / "README.md"
    assert main(["mdf", str(folder), "--dbc", str(readme)]) == 2
    assert capsys.readouterr().err.startswith(f"ecu-stub: {readme}:1:1: not a DBC file (expected the CAN database "
                                              "of the bus's frames, as configs/engine.dbc): invalid syntax")
    missing = tmp_path / "missing.dbc"
    assert main(["mdf", str(folder), "--dbc", str(missing)]) == 2
    assert capsys.readouterr().err == (f"ecu-stub: {missing}: cannot read the DBC file: No such file or directory "
                                       "(expected the CAN database of the bus's frames, as configs/engine.dbc)\n")
    assert not list(folder.glob("run*.mf4"))


def test_a_dbc_for_a_folder_without_a_bus_is_said_to_be_unused(engine_folder: Path,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["mdf", str(engine_folder), "--dbc", str(DBC)]) == 0
    out, err = capsys.readouterr()
    assert err == (f"ecu-stub: warning: --dbc {DBC} unused: {engine_folder} has neither a bus.blf (a scenario "
                   "folder's) nor CAN frames in its LCM log (a hilsim run with can.enabled and logging): run.mf4 holds "
                   "no bus logging\n")
    assert out == f"wrote {engine_folder / 'run.mf4'}\n"
    assert main(["mdf", str(engine_folder)]) == 0  # the DBC not asked for: nothing to say
    assert capsys.readouterr().err == ""


def log_the_bus(folder: Path, n_cycles: int = 20, dropped: int = 0) -> tuple[list[tuple[int, int, bytes, int]],
                                                                              list[float]]:
    """The folder's run.lcmlog as a run with the CAN bridge leaves it: per 10 ms tick (200 steps of
    50 us) ENG_Intake sent with a MAP that changes each cycle, and an ECU_Airpath received, logged
    before that tick's frames at the later step the I/O thread read it at (real time); the summary
    counts `dropped` frames a full ring lost. Returns (direction, id, bytes, step) in time order and
    the MAPs."""
    import lcm

    t = lcm_types()
    path = folder / "run.lcmlog"
    events = lcm.EventLog(str(path), "r")
    kept = [(ev.timestamp, ev.channel, ev.data) for ev in events]
    events.close()
    assert kept[-1][1] == "HILSIM_SUMMARY"
    summary = t.log_summary_t.decode(kept.pop()[2])
    logged, map_kpa = [], []
    out = lcm.EventLog(str(path), "w", overwrite=True)
    for utime, channel, data in kept:
        out.write_event(utime, channel, data)
    for k in range(n_cycles):
        map_kpa.append(40.0 + 0.5 * k)
        for name, values, direction, step in (
                ("ECU_Airpath", {"ThrottleCmd": 12.0 + k, "WastegateCmd": 100.0, "CamIntakeCmd": 0.0,
                                 "CamExhaustCmd": 0.0}, 0, 200 * k + 150),
                ("ENG_Intake", {"MAP": map_kpa[-1], "BoostPressure": 100.0, "MAF": 10.0}, 1, 200 * k)):
            m = t.can_frame_t()
            m.seq, m.step, m.t_s, m.id = len(logged), step, step * 50e-6, CODEC.db.get_message_by_name(name).frame_id
            m.extended, m.transmitted, m.length, m.data = False, bool(direction), 8, CODEC.encode(name, values, k)
            out.write_event(0, "HILSIM_CAN", m.encode())
            logged.append((direction, m.id, bytes(m.data), step))
    for field, n in (("channels", "HILSIM_CAN"), ("offered", len(logged) + dropped), ("published", len(logged)),
                     ("dropped", dropped), ("failed", 0)):
        setattr(summary, field, [*getattr(summary, field), n])
    summary.num_channels += 1
    out.write_event(0, "HILSIM_SUMMARY", summary.encode())
    out.close()
    return sorted(logged, key=lambda f: f[3]), map_kpa


def test_a_run_with_can_gets_the_bus_it_logged_into_run_mf4(engine_folder: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    """No bus.blf (a plain hilsim run): the frames the bridge sent and received, from its LCM log,
    in the layout and time base of a scenario's, Tx and Rx from the simulator's side."""
    frames, map_kpa = log_the_bus(engine_folder)
    assert main(["mdf", str(engine_folder), "--dbc", str(DBC)]) == 0
    assert capsys.readouterr().err == ""  # nothing unused: the DBC is attached
    with MDF(engine_folder / "run.mf4") as mdf:
        raw = mdf.get("CAN_DataFrame")
        assert "HILSIM_CAN" in raw.comment and "more that the logger's full ring dropped" not in raw.comment
        assert raw.timestamps == pytest.approx([step * 50e-6 for *_, step in frames])  # simulated time, in order
        assert list(raw.samples["CAN_DataFrame.Dir"]) == [d for d, *_ in frames]
        assert list(raw.samples["CAN_DataFrame.ID"]) == [i for _, i, *_ in frames]
        assert [bytes(b) for b in raw.samples["CAN_DataFrame.DataBytes"]] == [b for _, _, b, _ in frames]
        assert set(raw.samples["CAN_DataFrame.DataLength"]) == {8} and set(raw.samples["CAN_DataFrame.IDE"]) == {0}
        assert "airpath.p_im" in mdf.channels_db and "w0.execution" in mdf.channels_db
        decoded = mdf.extract_bus_logging({"CAN": [(str(DBC), 0)]})
    with decoded:
        intake = decoded.get("MAP")
        assert intake.samples == pytest.approx(map_kpa, abs=0.005)
        assert intake.timestamps == pytest.approx([0.01 * k for k in range(len(map_kpa))])
        assert decoded.get("ThrottleCmd").samples == pytest.approx([12.0 + k for k in range(len(map_kpa))], abs=0.01)


def test_frames_a_full_ring_dropped_are_said_in_the_bus_logging(engine_folder: Path) -> None:
    log_the_bus(engine_folder, n_cycles=3, dropped=5)
    assert main(["mdf", str(engine_folder)]) == 0
    with MDF(engine_folder / "run.mf4") as mdf:
        raw = mdf.get("CAN_DataFrame")
        assert len(raw.samples) == 6 and "5 more that the logger's full ring dropped" in raw.comment


def test_lcm_csv_writes_the_logged_frames_as_candump_does(engine_folder: Path) -> None:
    frames, _ = log_the_bus(engine_folder, n_cycles=2)
    log = read_log(engine_folder)
    head, rows = channel_table(log.channels["HILSIM_CAN"], log)
    assert head == ["seq", "step", "t_s", "direction", "frame"]
    assert [r[3] for r in rows] == ["Rx", "Tx", "Rx", "Tx"]  # in log order
    _, ident, data, step = frames[1]  # the first received one
    assert rows[0][1] == step and rows[0][4] == f"{ident:03X}#{data.hex().upper()}"
    assert log.channels["HILSIM_CAN"].gaps == [] and "HILSIM_CAN" not in log.other


def test_reading_the_bus_of_a_folder_without_one_says_none(engine_run: Path) -> None:
    assert read_bus(engine_run) is None


def test_report_html_renders_in_chromium_without_the_network(two_lags_realtime_run: Path, tmp_path: Path,
                                                             render: Render) -> None:
    folder = tmp_path / "run"
    shutil.copytree(two_lags_realtime_run, folder)
    assert main(["report", str(folder)]) == 0
    page = folder / "report.html"
    text = page.read_text()
    assert "http://" not in text.replace('xmlns="http://www.w3.org/2000/svg"', "") and "https://" not in text
    pixels, dom = render(page)
    assert pixels.shape[0] > 100 and pixels.std() > 0.01, "a blank screenshot"
    assert "<title>hilsim run: two_lags: completed</title>" in dom
    assert "wake latency histogram" in dom and "Deadlines" in dom and "Solvers" in dom


def test_report_of_an_engine_run_draws_the_engine_plots_inline(engine_folder: Path) -> None:
    assert main(["report", str(engine_folder)]) == 0
    text = (engine_folder / "report.html").read_text()
    assert text.count('src="data:image/png;base64,') == 3 and "engine_pv.png" in text


def test_report_html_shows_the_plots_the_folder_holds(two_lags_run: Path, tmp_path: Path) -> None:
    folder = tmp_path / "run"
    shutil.copytree(two_lags_run, folder)
    assert main(["plot", str(folder)]) == 0  # outputs.png and timing.png
    assert main(["lcm-plot", str(folder), "-s", "lag1/lag1.y"]) == 0  # run.png
    assert main(["report", str(folder)]) == 0
    text = (folder / "report.html").read_text()
    assert "none in this folder" not in text
    captions = [c.split(":")[0] for c in text.split("<figcaption>")[1:]]
    assert captions == ["outputs.png", "timing.png", "run.png"]
    assert text.count('src="data:image/png;base64,') == 3


def test_a_folder_that_is_no_run_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["mdf", str(tmp_path / "nothing")]) == 2
    assert capsys.readouterr().err == f"ecu-stub: {tmp_path / 'nothing'}: no such folder\n"
    assert main(["mdf", str(tmp_path)]) == 2
    assert f"ecu-stub: {tmp_path}: no report.json here or in {tmp_path / 'sim'}" in capsys.readouterr().err
    assert not (tmp_path / "nothing").exists()


def test_the_bus_side_does_not_load_asammdf_until_it_writes_a_file() -> None:
    """python-can would import asammdf and pandas at `import can` (37 s in the qemu guest, per
    process): the ECU and the scenario's bus load without it, and run.mf4 is still written."""
    code = ("import sys, ecu_stub.ecu.node, ecu_stub.scenario.runner, ecu_stub.scenario.files; assert 'asammdf' not in sys.modules, 'loaded'; "
            "import ecu_stub.files.mdf_file; assert 'asammdf' in sys.modules")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT / "build")
    assert r.returncode == 0, r.stderr


def scenario_result(report: dict | None) -> RunResult:
    """A scenario run's result with the stand-in bus: `report` None as a killed simulator leaves it."""
    s = Scenario.load(ROOT / "configs/scenarios/part_load_2500rpm.yaml", CODEC)
    return RunResult(s, Recording(["t"], [[0.0]]), report, -9 if report is None else 0, [], [],
                     [Outcome("simulator run", report is not None, "as the test says")], frames=stand_in_bus(5)[0])


def test_a_simulator_that_died_leaves_the_bus_and_the_verdict_and_no_measurement_file(tmp_path: Path) -> None:
    out = tmp_path / "run"
    (out / "sim").mkdir(parents=True)
    names = {p.name for p in write_scenario_files(scenario_result(None), CODEC, out, plot=False)}
    assert {"bus.blf", "bus.asc", "verdict.json", "verdict.txt", "scenario.csv"} <= names
    assert not (out / "run.mf4").exists() and not (out / "report.html").exists()


def test_a_batch_run_can_leave_the_measurement_files_out(engine_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    shutil.copytree(engine_run, out / "sim")
    report = json.loads((out / "sim/report.json").read_text())
    write_scenario_files(scenario_result(report), CODEC, out, plot=False, measurement_files=False)
    assert (out / "bus.blf").exists() and not (out / "run.mf4").exists() and not (out / "report.html").exists()
    write_scenario_files(scenario_result(report), CODEC, out, plot=False)
    assert (out / "run.mf4").exists() and (out / "report.html").exists()


def test_a_trace_lost_after_the_report_costs_the_measurement_files_not_the_verdict(
        engine_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    shutil.copytree(engine_run, out / "sim")
    (out / "sim/outputs.csv").unlink()  # killed between writing its report and its trace
    report = json.loads((out / "sim/report.json").read_text())
    names = {p.name for p in write_scenario_files(scenario_result(report), CODEC, out, plot=False)}
    assert {"bus.blf", "verdict.json"} <= names and not (out / "run.mf4").exists()
    assert f"ecu-stub: no run.mf4 or report.html: {out / 'sim/outputs.csv'}: no outputs trace" in capsys.readouterr().err
