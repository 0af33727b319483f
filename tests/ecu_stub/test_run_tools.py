"""ecu-stub's run-folder tools on a real hilsim run."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ecu_stub.cli import main
from ecu_stub.common.run_folder import RunFolderError, load_report, load_trace
from ecu_stub.report.summary import deadline_table

ROOT = Path(__file__).resolve().parents[2]
PNG = b"\x89PNG\r\n\x1a\n"


def test_trace_matches_the_analytic_first_lag(two_lags_run: Path) -> None:
    trace = load_trace(two_lags_run)
    y1 = trace.column("lag1/lag1.y")
    exact = 1 - np.exp(-trace.time_s / 0.5)
    assert float(abs(y1 - exact).max()) < 1e-9
    # lag2 lags behind lag1 and rises monotonically
    y2 = trace.column("lag2/lag2.y")
    assert (y2 <= y1 + 1e-12).all()
    assert (y2[1:] >= y2[:-1]).all()


def test_deadline_table_reports_the_run(two_lags_run: Path) -> None:
    table = deadline_table(load_report(two_lags_run))
    assert "completed, 2000 steps, afap, as fast as possible: no deadlines" in table
    assert "worker 1 (lag2)" in table
    assert "execution" in table
    # As fast as possible has no releases to be late for: as in hilsim's summary, no deadline figures.
    for absent in ("wake latency", "turnaround", "overruns", "period"):
        assert absent not in table, absent
    assert f"LCM log on file://{two_lags_run}/run.lcmlog?mode=w: 0 records dropped by full rings" in table


def test_deadline_table_of_a_realtime_run_has_the_deadlines(two_lags_realtime_run: Path) -> None:
    table = deadline_table(load_report(two_lags_realtime_run))
    assert "completed, 100 steps, realtime, period 1000.0 us, overrun policy continue" in table
    for present in ("wake latency", "execution", "turnaround", "overruns: "):
        assert table.count(present) == 2, present  # once per worker


def test_plot_writes_a_png(two_lags_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "p.png"
    assert main(["plot", str(two_lags_run), "-o", str(out)]) == 0
    assert out.read_bytes()[:8] == PNG
    assert (tmp_path / "timing.png").read_bytes()[:8] == PNG
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.png", "timing.png"]  # one page: no page numbers


def test_plot_makes_the_folder_of_its_output(two_lags_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "new/folder/a.png"
    assert main(["plot", str(two_lags_run), "-o", str(out)]) == 0
    assert out.read_bytes()[:8] == PNG


def test_unknown_column_and_missing_folder_are_clear(two_lags_run: Path, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plot", str(two_lags_run), "-c", "lag3/lag3.y", "-o", str(tmp_path / "x.png")]) == 2
    assert "no column 'lag3/lag3.y'" in capsys.readouterr().err
    assert main(["summary", str(tmp_path)]) == 2
    assert f"ecu-stub: {tmp_path}: no report.json here or in {tmp_path / 'sim'}" in capsys.readouterr().err
    assert main(["plot", str(two_lags_run), "-o", str(tmp_path)]) == 2
    assert f"ecu-stub: {tmp_path}: a folder (expected a file name" in capsys.readouterr().err


@pytest.fixture()
def scenario_folder(two_lags_run: Path, tmp_path: Path) -> Path:
    """A scenario folder's layout: the simulator's run in sim/."""
    folder = tmp_path / "scenario"
    shutil.copytree(two_lags_run, folder / "sim")
    return folder


def test_every_run_tool_takes_a_scenario_folder(scenario_folder: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["summary", str(scenario_folder)]) == 0
    assert "completed, 2000 steps, afap" in capsys.readouterr().out
    assert main(["plot", str(scenario_folder)]) == 0
    assert capsys.readouterr().out == f"wrote {scenario_folder / 'outputs.png'}, {scenario_folder / 'timing.png'}\n"
    assert main(["lcm-csv", str(scenario_folder)]) == 0
    assert capsys.readouterr().out.endswith(f"to {scenario_folder / 'sim/run_csv'}\n")
    assert main(["lcm-plot", str(scenario_folder), "-s", "lag1/lag1.y"]) == 0
    assert capsys.readouterr().out == f"wrote {scenario_folder / 'sim/run.png'}\n"


def test_engine_plots_take_a_scenario_folder(engine_run: Path, tmp_path: Path) -> None:
    shutil.copytree(engine_run, tmp_path / "sim")
    assert main(["engine-plots", str(tmp_path)]) == 0
    assert (tmp_path / "engine_pv.png").read_bytes()[:8] == PNG


@pytest.mark.parametrize("argv", [["summary"], ["plot"], ["engine-plots"], ["mdf"], ["report"], ["lcm-csv"],
                                  ["lcm-plot", "-s", "lag1/lag1.y"]], ids=lambda a: a[0])
def test_a_folder_that_does_not_exist_is_named_so(argv: list[str], tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "no_run"
    assert main([argv[0], str(missing), *argv[1:]]) == 2
    what = "no such file or folder (expected an LCM log or a run folder)" if argv[0].startswith("lcm") \
        else "no such folder"
    assert capsys.readouterr().err == f"ecu-stub: {missing}: {what}\n"
    assert not missing.exists()


def test_plot_says_the_path_it_wrote(two_lags_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """matplotlib adds .png to a name without a suffix: that is the file to name."""
    assert main(["plot", str(two_lags_run), "-o", str(tmp_path / "x")]) == 0
    assert capsys.readouterr().out == f"wrote {tmp_path / 'x.png'}, {tmp_path / 'timing.png'}\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["timing.png", "x.png"]


def test_output_piped_into_head_ends_quietly(two_lags_run: Path) -> None:
    """A reader that has gone (head, less quit early): no 'Broken pipe', no traceback, the shell's
    status of a tool ended by SIGPIPE."""
    read_end, write_end = os.pipe()
    os.close(read_end)  # gone before a byte is written: every write meets a closed pipe
    try:
        r = subprocess.run([Path(sys.executable).parent / "ecu-stub", "summary", two_lags_run], stdout=write_end,
                           stderr=subprocess.PIPE, text=True)
    finally:
        os.close(write_end)
    assert r.stderr == ""
    assert r.returncode == 128 + signal.SIGPIPE


# Every command that writes, with an output path under /proc (no folder can be made there).
UNWRITABLE = [
    ("plot", ["plot", "{two_lags}", "-o", "/proc/x/a.png"],
     "cannot write /proc/x/a.png: cannot create the output folder /proc/x:"),
    # the folder exists, the file cannot be made there: the OS's own error, with the path
    ("plot into /proc", ["plot", "{two_lags}", "-o", "/proc/a.png"], "/proc/a.png:"),
    ("engine-plots", ["engine-plots", "{engine}", "-o", "/proc/x/plots"],
     "cannot create the output folder /proc/x/plots:"),
    ("lcm-csv", ["lcm-csv", "{two_lags}", "-o", "/proc/x/csv"], "cannot create the output folder /proc/x/csv:"),
    ("lcm-plot", ["lcm-plot", "{two_lags}", "-s", "lag1/lag1.y", "-o", "/proc/x/a.png"],
     "cannot write /proc/x/a.png: cannot create the output folder /proc/x:"),
    # checked before the bus and the simulator: the scenario's files would be lost at its end
    ("scenario", ["scenario", str(ROOT / "configs/scenarios/tip_in_2500rpm.yaml"), "--out", "/proc/x/run"],
     "cannot create the output folder /proc/x/run:"),
]


@pytest.mark.parametrize("argv, message", [u[1:] for u in UNWRITABLE], ids=[u[0] for u in UNWRITABLE])
def test_an_unwritable_output_path_exits_3_with_the_path(argv: list[str], message: str, two_lags_run: Path,
                                                        engine_run: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = [a.format(two_lags=two_lags_run, engine=engine_run) for a in argv]
    assert main(args) == 3
    out, err = capsys.readouterr()
    assert err == f"ecu-stub: {message} No such file or directory\n"


# Every command that writes, with its output place below a file (or the file itself where a folder is
# expected): no folder can be made there, as under /proc, and it exits as hilsim's `--out FILE` does.
BELOW_A_FILE = [
    ("plot", ["plot", "{two_lags}", "-o", "{file}/a.png"], "cannot write {file}/a.png: cannot create the output "
                                                          "folder {file}: a file is there"),
    ("plot two below", ["plot", "{two_lags}", "-o", "{file}/x/a.png"],
     "cannot write {file}/x/a.png: cannot create the output folder {file}/x: Not a directory"),
    ("engine-plots", ["engine-plots", "{engine}", "-o", "{file}"], "cannot create the output folder {file}: "
                                                                  "a file is there"),
    ("lcm-csv", ["lcm-csv", "{two_lags}", "-o", "{file}"], "cannot create the output folder {file}: a file is there"),
    ("lcm-plot", ["lcm-plot", "{two_lags}", "-s", "lag1/lag1.y", "-o", "{file}/a.png"],
     "cannot write {file}/a.png: cannot create the output folder {file}: a file is there"),
]


@pytest.mark.parametrize("argv, message", [u[1:] for u in BELOW_A_FILE], ids=[u[0] for u in BELOW_A_FILE])
def test_an_output_place_below_a_file_exits_3_with_the_path(argv: list[str], message: str, two_lags_run: Path,
                                                           engine_run: Path, tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    file = tmp_path / "a_file"
    file.write_text("")
    assert main([a.format(two_lags=two_lags_run, engine=engine_run, file=file) for a in argv]) == 3
    assert capsys.readouterr().err == f"ecu-stub: {message.format(file=file)}\n"


def test_the_console_script_exits_3_without_a_traceback(two_lags_run: Path) -> None:
    r = subprocess.run([Path(sys.executable).parent / "ecu-stub", "plot", two_lags_run, "-o", "/proc/x/a.png"],
                       capture_output=True, text=True)
    assert r.returncode == 3
    assert r.stderr == ("ecu-stub: cannot write /proc/x/a.png: cannot create the output folder /proc/x: "
                        "No such file or directory\n")


def test_malformed_csv_names_the_line(tmp_path: Path) -> None:
    (tmp_path / "outputs.csv").write_text("t [s],a [1]\n0,1\n0.1,oops\n")
    with pytest.raises(RunFolderError, match=r"outputs.csv:3:"):
        load_trace(tmp_path)


def test_console_script_is_installed() -> None:
    r = subprocess.run([Path(sys.executable).parent / "ecu-stub", "--version"], capture_output=True, text=True)
    assert r.stdout.strip().startswith("ecu-stub ")
