"""docs/engine-model.md's engine figures are what its commands print: a change that moves them fails here."""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGE = (ROOT / "docs/engine-model.md").read_text()


def row(config: str) -> list[str]:
    """The cells of the engine table's row for `config`."""
    line = next(line for line in PAGE.splitlines() if line.startswith(f"| `{config}`"))
    return [c.strip() for c in line.strip("|").split("|")]


def figure(cell: str, pattern: str) -> tuple[float, float]:
    """The number `pattern` captures in a cell of the page, and half a unit of its last digit."""
    m = re.search(pattern, cell)
    assert m, (pattern, cell)
    text = m.group(1)
    decimals = len(text.split(".")[1]) if "." in text else 0
    return float(text), 0.5 * 10.0 ** -decimals * 1.001


def check(stated: tuple[float, float], measured: float, what: str) -> None:
    value, half_digit = stated
    assert abs(measured - value) <= half_digit, f"docs/engine-model.md says {what} {value}, the command gives {measured}"


def test_state_and_indicator_counts(hilsim: Path, tmp_path: Path) -> None:
    r = subprocess.run([hilsim, "run", ROOT / "configs/engine_2500rpm.yaml", "--duration", "0.001", "--out", tmp_path,
                        "--set", "logging.enabled=false"], capture_output=True, text=True, timeout=60)
    states, indicators = re.search(r"(\d+) states, (\d+) event indicators", r.stdout).groups()
    assert f"{states} states and {indicators} event indicators in all" in PAGE


@pytest.mark.parametrize("config", ["configs/engine_2500rpm.yaml", "configs/engine_full_load_3000rpm.yaml"])
def test_what_a_run_of_the_shipped_config_prints(hilsim: Path, tmp_path: Path, config: str) -> None:
    r = subprocess.run([hilsim, "run", ROOT / config, "--out", tmp_path], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    out = next(p for p in report["partitions"] if p["name"] == "airpath")["final_outputs"]
    cell = row(config)[2]
    check(figure(cell, r"MAP ([\d.]+) bar"), out["sensors.map"]["value"] / 1e5, "MAP [bar]")
    check(figure(cell, r"lambda ([\d.]+)"), out["sensors.lambda"]["value"], "lambda")
    check(figure(cell, r"([\d.]+) N m"), out["sensors.torque_brake_avg"]["value"], "brake torque [N m]")
    if "turbo" in cell:
        check(figure(cell, r"turbo (\d+) rpm"), out["sensors.turbo_speed"]["value"], "turbo speed [rpm]")


def test_what_the_test_cell_prints(hilsim: Path) -> None:
    r = subprocess.run([hilsim.parent / "tests/engine_test", "--gtest_filter=*ReferenceTable*"], capture_output=True,
                       text=True, timeout=300, env={**os.environ, "HILSIM_SOURCE_DIR": str(ROOT)})
    assert r.returncode == 0, r.stdout
    part = re.search(r"part load, 2500 rpm: MAP ([\d.]+) bar, torque ([\d.]+) N m, eta_ig ([\d.]+), lambda ([\d.]+), "
                     r"T_em (\d+) K", r.stdout)
    full = re.search(r"full load, 3000 rpm: torque ([\d.]+) N m, MAP ([\d.]+) bar, turbo (\d+) rpm, T_em (\d+) K, "
                     r"eta_ig ([\d.]+), p_peak ([\d.]+) bar", r.stdout)
    assert part and full, r.stdout
    cell = row("configs/engine_2500rpm.yaml")[3]
    for pattern, value, what in ((r"MAP ([\d.]+) bar", part[1], "MAP"), (r"([\d.]+) N m", part[2], "torque"),
                                 (r"efficiency ([\d.]+)", part[3], "eta_ig"), (r"lambda ([\d.]+)", part[4], "lambda"),
                                 (r"exhaust (\d+) K", part[5], "T_em")):
        check(figure(cell, pattern), float(value), what)
    cell = row("configs/engine_full_load_3000rpm.yaml")[3]
    for pattern, value, what in ((r"([\d.]+) N m", full[1], "torque"), (r"MAP ([\d.]+) bar", full[2], "MAP"),
                                 (r"turbo (\d+) rpm", full[3], "turbo"), (r"exhaust (\d+) K", full[4], "T_em"),
                                 (r"efficiency ([\d.]+)", full[5], "eta_ig"),
                                 (r"after firing TDC ([\d.]+) bar", full[6], "p_peak")):
        check(figure(cell, pattern), float(value), what)
