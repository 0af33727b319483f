"""build/bench/rhs_cost is a program too: usage, clear errors, any model of the catalog."""

from __future__ import annotations

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def rhs_cost(hilsim: Path, *args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([hilsim.parent / "bench/rhs_cost", *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=ROOT)


def test_help_and_bad_usage(hilsim: Path) -> None:
    r = rhs_cost(hilsim, "--help")
    assert r.returncode == 0 and "--evaluations" in r.stdout
    r = rhs_cost(hilsim, "--evaluations", "x")
    assert r.returncode == 2 and "--evaluations" in r.stderr


def test_a_missing_or_bad_config_is_named(hilsim: Path, tmp_path: Path) -> None:
    r = rhs_cost(hilsim, tmp_path / "nope.yaml")
    assert r.returncode == 2
    assert f"rhs_cost: configuration error: {tmp_path / 'nope.yaml'}" in r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "configs/two_lags.yaml").read_text().replace("priority: 80", "priority: 800"))
    bad.with_name("params").mkdir()
    (tmp_path / "params/two_lags.yaml").write_text((ROOT / "configs/params/two_lags.yaml").read_text())
    r = rhs_cost(hilsim, bad)
    assert r.returncode == 2 and "'executive.priority'" in r.stderr and "Traceback" not in r.stderr


def test_a_model_without_a_crankshaft_is_timed(hilsim: Path) -> None:
    # Once died with SIGFPE: the engine cycle was hard-coded.
    r = rhs_cost(hilsim, "configs/two_lags.yaml", "--evaluations", "1000")
    assert r.returncode == 0, r.stderr
    rows = {line.split()[0]: line.split()[1:] for line in r.stdout.splitlines()[2:]}
    assert set(rows) == {"monolithic", "lag1", "lag2"}
    assert rows["monolithic"][0] == "2"  # states
