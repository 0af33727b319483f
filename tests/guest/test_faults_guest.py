"""Failure testing in the guest, on its real vcan0: every shipped fault scenario
(configs/scenarios/faults/) passes in lock-step, the stub ECU setting the code it asserts within
the asserted time; a run with faults is byte-identical twice; each fault is in the report, the
LCM log and ENG_Status's FaultActive bit. One guest boot runs them all, one after another, the
engine on the guest's one CPU (ENGINE_ON_ONE_CPU, conftest.py); the tests read what they left.
Wall times are printed, never judged."""

from __future__ import annotations

import csv
import json
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

from ecu_stub.files.lcm_log import read_log

ROOT = Path(__file__).resolve().parents[2]
InGuest = Callable[..., subprocess.CompletedProcess[str]]  # the fixture in conftest.py
OUT = ROOT / "build/guest_faults"
SCENARIOS = sorted((ROOT / "configs/scenarios/faults").glob("*.yaml"))
TWICE = "lambda_stuck_lean"  # run again after the others, with the same worker layout
CPU = 0  # the one worker's (ENGINE_ON_ONE_CPU)


def script() -> str:
    names = [p.stem for p in SCENARIOS] + [TWICE]
    return f"""set -u
out={OUT}
rm -rf $out && mkdir -p $out
for name in {' '.join(names)}; do
  s=configs/scenarios/faults/$name.yaml; [ -e $out/$name.rc ] && name=$name.again
  start=$(date +%s.%N)
  # Judged by their verdicts and logs; run.mf4 and report.html are the closed-loop guest test's to read.
  .venv/bin/ecu-stub scenario $s --lockstep --emulated --no-measurement-files --sim-set "$HILSIM_ENGINE_ON_ONE_CPU" \\
    --out $out/$name > $out/$name.txt 2>&1
  echo $? > $out/$name.rc
  echo $start $(date +%s.%N) > $out/$name.wall
done
true
"""


@pytest.fixture(scope="module")
def runs(in_guest: InGuest) -> Path:
    r = in_guest("bash", "-c", script(), timeout_s=1200, suite="fault scenarios")
    assert r.returncode == 0, r.stdout + r.stderr
    return OUT


@pytest.mark.parametrize("scenario", [p.stem for p in SCENARIOS])
def test_each_fault_scenario_passes_with_the_ecu_reacting_as_asserted(runs: Path, scenario: str) -> None:
    text = (runs / f"{scenario}.txt").read_text()
    start, end = (float(t) for t in (runs / f"{scenario}.wall").read_text().split())
    print(f"{scenario}: {end - start:.1f} s guest wall in lock-step")
    assert (runs / f"{scenario}.rc").read_text().strip() == "0", text[-4000:]
    assert "Verdict: PASS" in text, text[-4000:]
    report = json.loads((runs / scenario / "sim/report.json").read_text())
    for f in report["can"]["faults"]:  # each fault acted, from its start
        assert f["applied"] > 0 and f["first_s"] >= f["at_s"] - 1e-9, f


def test_a_run_with_faults_is_identical_twice_in_lock_step(runs: Path) -> None:
    for name in ("scenario.csv", "sim/outputs.csv", "verdict.txt"):
        assert (runs / TWICE / name).read_bytes() == (runs / f"{TWICE}.again" / name).read_bytes(), name
    # What keeps a tick's frames in order on vcan: they leave from one CPU, worker 0's.
    for folder in (TWICE, f"{TWICE}.again"):
        assert json.loads((runs / folder / "sim/report.json").read_text())["can"]["io_thread"]["core"] == CPU


def test_a_fault_is_in_the_report_the_lcm_log_and_on_the_bus(runs: Path) -> None:
    folder = runs / TWICE
    (fault,) = json.loads((folder / "sim/report.json").read_text())["can"]["faults"]
    assert fault["fault"] == "Lambda stuck at 1.2 from 1 s" and abs(fault["first_s"] - 1.0) < 1e-9
    events = read_log(folder / "sim").channels["HILSIM_EVENTS"].messages
    inserted = [m for m in events if m.kind == "fault_inserted"]
    assert [(m.subject, round(m.t_s, 3)) for m in inserted] == [("fault 0: Lambda stuck at 1.2 from 1 s", 1.0)]
    with (folder / "scenario.csv").open() as f:
        rows = list(csv.reader(f))
    names = [c.split(" [")[0] for c in rows[0]]
    t, active, lam = (names.index(c) for c in ("t", "FaultActive", "Lambda"))
    seen = [(float(r[t]), r[active], r[lam]) for r in rows[1:] if r[active] not in ("nan", "")]
    assert all(a == "0" for tt, a, _ in seen if tt < 0.95) and all(a == "1" for tt, a, _ in seen if tt > 1.15)
    assert all(float(x) == 1.2 for tt, _, x in seen if tt > 1.05)  # what the ECU read
