"""`ecu-stub engine-plots` on a real engine run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ecu_stub.cli import main
from ecu_stub.plots.engine import last_cycles
from ecu_stub.common.run_folder import load_trace

PNG = b"\x89PNG\r\n\x1a\n"


def test_engine_plots_writes_the_three_pngs(engine_run: Path, tmp_path: Path) -> None:
    assert main(["engine-plots", str(engine_run), "-o", str(tmp_path)]) == 0
    for name in ("engine_pressure.png", "engine_pv.png", "engine_map_torque.png"):
        assert (tmp_path / name).read_bytes()[:8] == PNG, name


def test_the_plotted_cycle_is_an_engine_cycle(engine_run: Path) -> None:
    trace = load_trace(engine_run)
    rows, deg = last_cycles(trace, 1)
    assert deg[0] < 2.0 and deg[-1] > 718.0
    # Each cylinder peaks just after its own firing TDC (firing order 1-3-4-2).
    for cyl, tdc in (("cyl1", 0.0), ("cyl3", 180.0), ("cyl4", 360.0), ("cyl2", 540.0)):
        p = trace.port(f"{cyl}.p")[rows]
        after_tdc = (deg[int(np.argmax(p))] - tdc) % 720.0
        assert 0.0 < after_tdc < 40.0, cyl
        assert p.max() > 10 * p.min(), cyl


def test_engine_plots_needs_an_engine_run(two_lags_run: Path, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["engine-plots", str(two_lags_run), "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "is it a run of the engine model?" in err
    # The folder, and what it lacks.
    assert err.startswith(f"ecu-stub: {two_lags_run}: no crankshaft.theta, cyl1.p, "), err
    assert "sensors.torque_brake_avg in outputs.csv" in err, err
