"""A run that diverges is a failure, never "Run completed": a state, derivative or output that
turns NaN or infinite ends it through the solver-failure path (exit 1), naming the partition, the
variable, the step and the time, with outputs.csv and report.json written up to the last step every
partition completed. The engine under explicit Euler at a 1 ms step, and a stiff FMU (the Lag test
FMU with tau = 0.1 ms) under `hilsim simulate --solver euler` at 10 ms."""

from __future__ import annotations

import csv
import json
import math
import os
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LAG = Path(os.environ.get("HILSIM_BUILD_DIR", ROOT / "build")) / "tests/fmus/fmi2/Lag.fmu"


def finite_rows(path: Path) -> list[list[float]]:
    with path.open() as f:
        rows = [[float(x) for x in r] for r in list(csv.reader(f))[1:]]
    assert rows and all(math.isfinite(v) for r in rows for v in r), path
    return rows


def test_the_engine_diverging_under_explicit_euler_fails_naming_the_state(hilsim: Path, tmp_path: Path) -> None:
    r = subprocess.run([hilsim, "run", ROOT / "configs/engine_2500rpm.yaml", "--duration", "0.05", "--set",
                        "solver.method=euler", "--set", "executive.communication_step_s=0.001", "--set",
                        "solver.step_s=0.001", "--out", tmp_path], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "Run completed" not in r.stdout
    m = re.search(r"Run failed: solver failed in partition '(\w+)' at t = ([\d.]+) s \(step (\d+)\): state '([\w.]+)' "
                  r"is -?(nan|inf) after the step to t = ([\d.]+) s: the integration diverged", r.stdout)
    assert m, r.stdout
    partition, t, step, state = m.group(1), float(m.group(2)), int(m.group(3)), m.group(4)
    assert state.startswith(partition + ".") and abs(t - step * 1e-3) < 1e-9 and 0 < step < 50
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["end"] == "solver_failed" and report["steps_done"] == step
    rows = finite_rows(tmp_path / "outputs.csv")
    assert rows[-1][0] < t  # up to the last step every partition completed, not the one that failed


def test_a_stiff_fmu_under_explicit_euler_fails_instead_of_writing_nan(hilsim: Path, tmp_path: Path) -> None:
    r = subprocess.run([hilsim, "simulate", LAG, "--out", tmp_path, "--duration", "5", "--output-interval", "0.01",
                        "--step", "0.01", "--solver", "euler", "--set", "tau=1e-4", "--set", "u=1"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stdout + r.stderr
    assert re.search(r"solver failed in partition 'Lag' at t = [\d.]+ s \(step \d+\): state 'Lag\.x' is -?(inf|nan)",
                     r.stdout), r.stdout
    rows = finite_rows(tmp_path / "outputs.csv")
    assert 1.0 < rows[-1][0] < 5.0  # x grows 99-fold a step: it overflows after about 150 steps
