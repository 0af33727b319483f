"""ecu-stub's run-folder tools on a real hilsim run."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ecu_stub.cli import main
from ecu_stub.run_folder import RunFolderError, load_report, load_trace
from ecu_stub.summary import deadline_table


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
    assert "completed, 2000 steps, afap" in table
    assert "worker 1 (lag2)" in table
    assert "execution" in table
    assert "wake latency" not in table  # afap has no releases to be late for
    assert f"LCM log on file://{two_lags_run}/run.lcmlog?mode=w: 0 records dropped by full rings" in table


def test_plot_writes_a_png(two_lags_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "p.png"
    assert main(["plot", str(two_lags_run), "-o", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "timing.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_unknown_column_and_missing_folder_are_clear(two_lags_run: Path, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plot", str(two_lags_run), "-c", "lag3/lag3.y", "-o", str(tmp_path / "x.png")]) == 2
    assert "no column 'lag3/lag3.y'" in capsys.readouterr().err
    assert main(["summary", str(tmp_path)]) == 2
    assert "no report (is this a hilsim run folder?)" in capsys.readouterr().err


def test_malformed_csv_names_the_line(tmp_path: Path) -> None:
    (tmp_path / "outputs.csv").write_text("t [s],a [1]\n0,1\n0.1,oops\n")
    with pytest.raises(RunFolderError, match=r"outputs.csv:3:"):
        load_trace(tmp_path)


def test_console_script_is_installed() -> None:
    r = subprocess.run([Path(sys.executable).parent / "ecu-stub", "--version"], capture_output=True, text=True)
    assert r.stdout.strip().startswith("ecu-stub ")
