"""Failure testing in the qemu guest, on its real vcan0: every shipped fault scenario
(configs/scenarios/faults/) passes in lock-step, the stub ECU setting the code it asserts within
the asserted time; a run with faults is byte-identical twice; each fault is in the report, the
LCM log and ENG_Status's FaultActive bit. One guest boot runs them all, two at a time; the tests
read what they left. Wall times are printed, never judged."""

from __future__ import annotations

import csv
import json
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml

from ecu_stub.lcm_log import read_log

ROOT = Path(__file__).resolve().parents[2]
InGuest = Callable[..., subprocess.CompletedProcess[str]]  # the fixture in conftest.py
OUT = ROOT / "build/guest_faults"
SCENARIOS = sorted((ROOT / "configs/scenarios/faults").glob("*.yaml"))
TWICE = "lambda_stuck_lean"
# Two queues at once, each on a bus and a CPU of its own (the simulator one
# worker there, the ECU and the bench free to run on either): a lock-step
# run alternates between the simulator and the ECU, so one queue leaves a
# guest CPU idle most of the time. Balanced by simulated time; the run made
# twice stays in one queue, with the same worker layout both times.
QUEUES = (("vcan0", 0), ("vcan1", 1))
ONE_WORKER = "executive.workers=[{{cpu: {cpu}, partitions: [airpath, cyl1, cyl2, cyl3, cyl4]}}]"


def queues() -> list[list[str]]:
    """The scenarios over QUEUES, longest first to the least loaded; TWICE again after itself."""
    lists: list[list[str]] = [[] for _ in QUEUES]
    load = [0.0] * len(QUEUES)
    for duration, name in sorted(((float(yaml.safe_load(p.read_text())["duration_s"]), p.stem) for p in SCENARIOS),
                                 reverse=True):
        q = load.index(min(load))
        lists[q] += [name, name] if name == TWICE else [name]
        load[q] += duration * (2 if name == TWICE else 1)
    return lists


def script() -> str:
    lines = [f"set -u\nout={OUT}\nrm -rf $out && mkdir -p $out\nip link add dev vcan1 type vcan && ip link set up vcan1"]
    lines.append("""run() {  # CHANNEL WORKERS SCENARIO...
  channel=$1 workers=$2; shift 2
  for name in "$@"; do
    s=configs/scenarios/faults/$name.yaml; [ -e $out/$name.rc ] && name=$name.again
    start=$(date +%s.%N)
    # Judged by their verdicts and logs; run.mf4 and report.html (40-60 s a run in the guest) are
    # the closed-loop guest test's to read.
    .venv/bin/ecu-stub scenario $s --lockstep --emulated --channel $channel --no-measurement-files \\
      --sim-set "$workers" --out $out/$name > $out/$name.txt 2>&1
    echo $? > $out/$name.rc
    echo $start $(date +%s.%N) > $out/$name.wall
  done
}""")
    for (channel, cpu), names in zip(QUEUES, queues()):
        lines.append(f"run {channel} '{ONE_WORKER.format(cpu=cpu)}' {' '.join(names)} &")
    lines.append("wait\ntrue")
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def runs(in_guest: InGuest) -> Path:
    r = in_guest("bash", "-c", script(), timeout_s=1200)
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
    cpu = next(c for (_, c), names in zip(QUEUES, queues()) if TWICE in names)
    for folder in (TWICE, f"{TWICE}.again"):
        assert json.loads((runs / folder / "sim/report.json").read_text())["can"]["io_thread"]["core"] == cpu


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
