"""`hilsim run --save-state FILE` and `run.initial_state: FILE`: a run continued from a saved one
is, value for value, the run it continues (fixed-step solvers, both couplings, both holds); at another
communication step it is a warm start from where the saved run ended; a state that does not fit
the run is refused naming the file, the key and what differs."""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
ENGINE = ROOT / "configs/engine_2500rpm.yaml"
LAGS = ROOT / "configs/two_lags.yaml"
QUIET = ["--mode", "afap", "--set", "logging.enabled=false", "--set", "trace.every_n_steps=1"]


def run(hilsim: Path, config: Path, out: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([hilsim, "run", config, "--out", out, *QUIET, *args], capture_output=True, text=True,
                          timeout=300)


def rows(path: Path) -> np.ndarray:
    with path.open() as f:
        return np.array([[float(x) for x in r] for r in list(csv.reader(f))[1:]])


# Under the first-order hold the state carries the inputs' last samples, where the line starts.
@pytest.mark.parametrize("config, seconds, coupling, hold", [
    (ENGINE, 0.2, "relaxed", "zero"), (ENGINE, 0.2, "strict", "zero"), (LAGS, 2.0, "relaxed", "zero"),
    (ENGINE, 0.2, "relaxed", "first"), (LAGS, 2.0, "strict", "first")])
def test_a_continued_run_is_the_run_it_continues(hilsim: Path, tmp_path: Path, config: Path, seconds: float,
                                                 coupling: str, hold: str) -> None:
    c = ["--set", f"executive.coupling={coupling}", "--set", f"executive.input_hold={hold}"]
    assert run(hilsim, config, tmp_path / "whole", "--duration", str(seconds), *c).returncode == 0
    half = str(seconds / 2)
    r = run(hilsim, config, tmp_path / "first", "--duration", half, *c, "--save-state", tmp_path / "state.json")
    assert r.returncode == 0 and str(tmp_path / "state.json") in r.stdout, r.stdout + r.stderr
    state = json.loads((tmp_path / "state.json").read_text())
    assert state["coupling"] == coupling and state["steps"] > 0
    r = run(hilsim, config, tmp_path / "second", "--duration", half, *c, "--set",
            f"run.initial_state={tmp_path / 'state.json'}")
    assert r.returncode == 0, r.stdout + r.stderr
    whole, second = rows(tmp_path / "whole/outputs.csv"), rows(tmp_path / "second/outputs.csv")
    tail = whole[len(whole) - len(second):]
    np.testing.assert_allclose(second[:, 0] + seconds / 2, tail[:, 0], rtol=0, atol=1e-9)  # its clock restarts at 0
    assert np.array_equal(second[:, 1:], tail[:, 1:])  # every output, bit for bit


def test_a_state_saved_at_another_communication_step_is_a_warm_start(hilsim: Path, tmp_path: Path) -> None:
    """The guest runs the closed loop at 100 us from a state saved at 50 us: the engine goes on
    from where it was (the manifolds and speeds a cold start would take seconds to reach)."""
    assert run(hilsim, ENGINE, tmp_path / "whole", "--duration", "0.2").returncode == 0
    r = run(hilsim, ENGINE, tmp_path / "first", "--duration", "0.1", "--save-state", tmp_path / "state.json")
    assert r.returncode == 0, r.stdout + r.stderr
    r = run(hilsim, ENGINE, tmp_path / "warm", "--duration", "0.1", "--set", "executive.communication_step_s=1e-4",
            "--set", f"run.initial_state={tmp_path / 'state.json'}")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "saved at a 50 us communication step, this run's is 100 us (not an exact continuation)" in r.stdout
    with (tmp_path / "whole/outputs.csv").open() as f:
        names = next(csv.reader(f))
    whole, warm = rows(tmp_path / "whole/outputs.csv"), rows(tmp_path / "warm/outputs.csv")
    tail = whole[len(whole) // 2::2]  # the second half at the warm run's 100 us rows
    assert len(warm) == len(tail)
    for name in ("airpath/airpath.p_im [Pa]", "airpath/airpath.p_boost [Pa]", "airpath/airpath.omega_tc [rad/s]"):
        i = names.index(name)
        np.testing.assert_allclose(warm[:, i], tail[:, i], rtol=0.01, err_msg=name)
        assert abs(whole[0, i] - tail[0, i]) > 0.02 * abs(tail[0, i]), name  # a cold start is not there


def test_a_state_that_does_not_fit_the_run_is_refused_naming_what_differs(hilsim: Path, tmp_path: Path) -> None:
    state = tmp_path / "lags.json"
    assert run(hilsim, LAGS, tmp_path / "lags", "--duration", "0.15", "--save-state", state).returncode == 0
    cases = {
        (ENGINE, ()): "was saved from model 'two_lags', this run's is 'engine'",
        (LAGS, ("--set", "executive.coupling=strict")): "was saved under relaxed coupling, this run is strict",
        (LAGS, ("--set", "executive.communication_step_s=0.004")):
            "its end, t = 0.150000 s, is not a whole number of this run's 4000.000000 us steps",
        (LAGS, ("--set", "model.layout=monolithic", "--set", "executive.workers=[{partitions: [monolithic]}]")):
            "was saved from the partitioned layout, this run is monolithic",
    }
    for (config, extra), want in cases.items():
        r = run(hilsim, config, tmp_path / "x", "--duration", "0.1", "--set", f"run.initial_state={state}", *extra)
        assert r.returncode == 2 and "'run.initial_state'" in r.stderr and want in r.stderr, (want, r.stderr)
    broken = tmp_path / "broken.json"
    broken.write_text('{"hilsim_state": 1, "model": "two_lags"}')
    r = run(hilsim, LAGS, tmp_path / "x", "--duration", "0.1", "--set", f"run.initial_state={broken}")
    assert r.returncode == 2 and "missing or malformed entry" in r.stderr, r.stderr
    r = run(hilsim, LAGS, tmp_path / "x", "--duration", "0.1", "--set", f"run.initial_state={tmp_path / 'none.json'}")
    assert r.returncode == 2 and "no such state file" in r.stderr, r.stderr
