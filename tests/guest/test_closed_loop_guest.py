"""The closed loop in the guest: the part-load scenario paced with the stub ECU
runs; without an ECU the simulator's fail-safes engage and the scenario
fails saying so; a killed simulator trips the ECU's watchdog; the ECU's
frames leave on their period (candump timestamps); lock-step gives the
paced run's verdicts; the measurement files hold what was on the bus (bus.blf
and bus.asc against candump's ECU frames, run.mf4's bus logging against scenario.csv) and
report.html renders. One guest boot runs them all; the tests read what they
left, on the host. The guest paces the runs at x0.1 with a 100 us step, the engine on its one CPU
(ENGINE_ON_ONE_CPU, conftest.py)."""

from __future__ import annotations

import csv
import json
import re
import statistics
import subprocess
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from ecu_stub.files.lcm_log import event_values, read_log

ROOT = Path(__file__).resolve().parents[2]
InGuest = Callable[..., subprocess.CompletedProcess[str]]  # the fixture in conftest.py
OUT = ROOT / "build/guest_closed_loop"
FACTOR = 0.1
ECU_PERIOD_S = 0.010  # configs/ecu/ecu_stub.yaml period_ms, simulated
ECU_IDS, ECU_MASK = 0x200, 0x7F0  # candump's filter: the ECU's command frames (0x200-0x202 in configs/engine.dbc)

# Paced, the short scenario: the default one (20 s) is judged in lock-step (test_lockstep_guest.py),
# and at x0.1 it would take 200 s of the test command's time for a verdict that the guest's pace
# decides.
PACED = "configs/scenarios/part_load_2500rpm.yaml"
# The guest's settings, shared by the runs: paced at x0.1, a 100 us step.
STEP = ('--sim-set executive.communication_step_s=1e-4 --sim-set solver.step_s=1e-4 '
        '--sim-set "$HILSIM_ENGINE_ON_ONE_CPU"')
RUN = (f".venv/bin/ecu-stub scenario {{scenario}} --realtime-factor {FACTOR} --priority 85 --emulated "
       f"{STEP} --out {{out}}")

SCRIPT = f"""
set -u
out={OUT}
rm -rf $out && mkdir -p $out
candump -L vcan0,{ECU_IDS:X}:{ECU_MASK:X} > $out/ecu_frames.log & dump=$!
{RUN.format(scenario=PACED, out="$out/default")} > $out/default.txt 2>&1
echo $? > $out/default.rc
kill $dump
.venv/bin/ecu-stub scenario {PACED} --lockstep --emulated {STEP} --out $out/lockstep \
  > $out/lockstep.txt 2>&1
echo $? > $out/lockstep.rc
{RUN.format(scenario="configs/scenarios/part_load_2500rpm.yaml", out="$out/no_ecu")} --no-ecu > $out/no_ecu.txt 2>&1
echo $? > $out/no_ecu.rc
.venv/bin/ecu-stub ecu --realtime-factor {FACTOR} --priority 85 --duration 120 > $out/ecu_alone.txt 2>&1 & ecu=$!
# Its imports take seconds in a guest: start the simulator once it listens.
for i in $(seq 600); do grep -q "waiting for engine frames" $out/ecu_alone.txt && break; sleep 0.1; done
build/hilsim run configs/engine_can.yaml --realtime-factor {FACTOR} --duration 1 --set executive.communication_step_s=1e-4 \
  --set solver.step_s=1e-4 --set "$HILSIM_ENGINE_ON_ONE_CPU" --out $out/ecu_alone > $out/ecu_alone_sim.txt 2>&1
sleep 2; kill $ecu; wait $ecu; echo $? > $out/ecu_alone.rc
# Killed 3 s into its run (30 s of wall clock at x0.1, however slow the guest),
# not at a time after its start: the header is printed once the run is built.
(while ! grep -qs "s simulated" $out/killed/sim/stdout.txt; do sleep 0.2; done; sleep 3; pkill -9 -x hilsim) &
{RUN.format(scenario="configs/scenarios/part_load_2500rpm.yaml", out="$out/killed")} > $out/killed.txt 2>&1
echo $? > $out/killed.rc
true
"""


@pytest.fixture(scope="module")
def runs(in_guest: InGuest) -> Path:
    r = in_guest("bash", "-c", SCRIPT, timeout_s=1200, suite="closed loop")
    assert r.returncode == 0, r.stdout + r.stderr
    return OUT


def output(runs: Path, name: str) -> tuple[int, str]:
    return int((runs / f"{name}.rc").read_text()), (runs / f"{name}.txt").read_text()


def test_a_scenario_runs_paced_with_the_stub_ecu(runs: Path) -> None:
    """Paced at x0.1 under TCG the guest misses most deadlines (and by how much depends on the host's
    load), so what the control achieves there is a figure, printed; the verdict that counts is the
    lock-step run's (test_lockstep_guest.py). Judged here: the run completes, every command frame
    arrives valid, the log is whole."""
    rc, text = output(runs, "default")
    print("\n".join(line for line in text.splitlines() if line.startswith(("  PASS", "  FAIL", "  SKIP", "Verdict"))))
    assert "PASS  simulator run" in text and "PASS  ECU watchdog" in text and "PASS  no command fail-safe" in text, \
        text[-6000:]
    for name in ("scenario.csv", "scenario.png", "junit.xml", "sim/report.json", "sim/outputs.csv"):
        assert (runs / "default" / name).exists(), name
    report = json.loads((runs / "default/sim/report.json").read_text())
    assert all(rx["failsafe_entries"] == 0 for rx in report["can"]["receive"])
    # The run's LCM log: no CAN fault, the bridge's totals every 100 ms, and
    # every record the guest's workers offered is in it or counted dropped.
    log = read_log(runs / "default/sim")
    can = [m for m in log.channels["HILSIM_EVENTS"].messages if m.producer == "can_bridge"]
    assert [m.kind for m in can if m.kind != "status"] == []
    accepted = [event_values(m)["frames_accepted"] for m in can]
    assert len(accepted) >= 29 and accepted == sorted(accepted) and accepted[-1] > 0  # 3 s, one each 100 ms
    for name, ch in log.channels.items():
        assert len(ch.messages) + ch.missing == ch.offered and ch.missing == ch.dropped, name


def verdicts(folder: Path) -> dict[str, tuple[str, str]]:
    """Each assertion's PASS/FAIL/SKIP and its deciding value, from verdict.txt."""
    lines = (folder / "verdict.txt").read_text().splitlines()
    rows = (re.match(r"  (PASS|FAIL|SKIP)  (.+?)  (.*)$", line) for line in lines)
    return {m.group(2).strip(): (m.group(1), m.group(3)) for m in rows if m}


def test_lock_step_gives_the_verdicts_of_a_real_time_run_that_kept_its_deadlines(runs: Path) -> None:
    """The part-load scenario paced at x0.1 and in lock-step, at one step. A real-time run with no
    overrun and no late command gives the lock-step run's verdicts, assertion by assertion; under
    TCG the paced run misses deadlines, so there the comparison is printed, not judged."""
    paced, locked = verdicts(runs / "default"), verdicts(runs / "lockstep")
    assert (runs / "lockstep.rc").read_text().strip() == "0", (runs / "lockstep.txt").read_text()[-3000:]
    assert "Verdict: PASS" in (runs / "lockstep.txt").read_text()
    assert paced.keys() == locked.keys() and len(paced) >= 5
    for name in paced:
        print(f"{name}: x{FACTOR} {paced[name][0]} {paced[name][1]} | lock-step {locked[name][0]} {locked[name][1]}")
    report = json.loads((runs / "default/sim/report.json").read_text())
    overruns = sum(w["overruns"] for w in report["workers"])
    late = re.search(r"(\d+) periods late", (runs / "default.txt").read_text())
    if overruns or not late or int(late.group(1)):
        pytest.skip(f"the paced run had {overruns} overruns and {late.group(1) if late else '?'} late ECU periods "
                    "(TCG): the comparison's precondition does not hold here; printed above")
    assert {k: v[0] for k, v in paced.items()} == {k: v[0] for k, v in locked.items()}


def test_without_an_ecu_the_failsafes_engage_and_the_scenario_fails_saying_why(runs: Path) -> None:
    rc, text = output(runs, "no_ecu")
    assert rc == 1
    assert "FAIL  no command fail-safe" in text
    assert re.search(r"fail-safe engaged: ECU_Airpath timeout at t = 0\.0[5-7]\d s", text), text[-3000:]
    assert "Verdict: FAIL" in text
    # The LCM log has the same story: a timeout event per ECU frame at 50-70 ms.
    events = read_log(runs / "no_ecu/sim").channels["HILSIM_EVENTS"].messages
    timeouts = {m.subject: m.t_s for m in events if m.kind == "fault" and m.detail == "timeout"}
    ecu_frames = ("ECU_Airpath", "ECU_Ignition", "ECU_Fuel")
    assert all(0.05 < timeouts.get(f, -1) <= 0.07 for f in ecu_frames), timeouts


def test_a_killed_simulator_trips_the_ecu_watchdog(runs: Path) -> None:
    rc, text = output(runs, "killed")
    assert rc == 1
    assert "FAIL  simulator run" in text and "simulator ended early: exit code -9" in text, text[-3000:]
    assert re.search(r"watchdog: no engine frame for \d+ ms \(limit 100 ms\): safe state", text)
    assert "FAIL  ECU watchdog" in text and "no engine frames, safe state" in text


def test_the_ecu_alone_closes_the_loop_with_a_simulator_started_by_hand(runs: Path) -> None:
    """`ecu-stub ecu` beside `hilsim run`, as a user runs their own pair."""
    report = json.loads((runs / "ecu_alone/report.json").read_text())
    rx = {r["frame"]: r for r in report["can"]["receive"]}
    for name in ("ECU_Airpath", "ECU_Ignition", "ECU_Fuel"):
        assert rx[name]["accepted"] > 80 and rx[name]["failsafe_entries"] == 0, rx[name]
    log = (runs / "ecu_alone.txt").read_text()
    assert (runs / "ecu_alone.rc").read_text().strip() == "0", log  # SIGTERM ends it cleanly
    assert "ECU on vcan0" in log and "engine frames seen: running" in log
    assert "watchdog: no engine frame" in log  # the simulator's end, seen by the ECU


def candump_frames(path: Path) -> list[tuple[float, int, bytes]]:
    """(timestamp, ID, data) of each frame of a `candump -L` log."""
    out = []
    for line in path.read_text().splitlines():
        m = re.match(r"\((\d+\.\d+)\) vcan0 (\w+)#([0-9A-Fa-f]*)$", line.strip())
        if m:
            out.append((float(m.group(1)), int(m.group(2), 16), bytes.fromhex(m.group(3))))
    return out


def test_the_ecu_frames_leave_one_per_period(runs: Path) -> None:
    """Checked from the frames (the guest's pace under TCG is no test of timing): each command frame
    goes out once per period, its rolling counter (bits 52-55) stepping by one, none lost or doubled.
    The gaps between candump timestamps are printed as figures."""
    frames: dict[str, list[tuple[float, int]]] = defaultdict(list)
    for t, frame_id, data in candump_frames(runs / "ecu_frames.log"):
        frames[f"{frame_id:X}"].append((t, data[6] >> 4))
    nominal = ECU_PERIOD_S / FACTOR
    for frame_id in ("200", "201", "202"):
        got = frames[frame_id]
        assert len(got) > 100, frame_id
        counters = [c for _, c in got]
        assert all((b - a) % 16 == 1 for a, b in zip(counters, counters[1:])), frame_id
        gaps = [b - a for (a, _), (b, _) in zip(got, got[1:])]
        print(f"0x{frame_id}: {len(got)} frames, candump gap mean {statistics.mean(gaps) * 1e3:.1f} ms, median "
              f"{statistics.median(gaps) * 1e3:.1f} ms (nominal {nominal * 1e3:.0f} ms)")


def test_bus_blf_and_asc_hold_the_frames_candump_saw(runs: Path) -> None:
    """python-can's readers against an independent capture of the same bus: candump, running beside
    the paced scenario with the ECU's IDs (taking the whole bus, candump, a SCHED_OTHER process
    beside the SCHED_FIFO workers, drops frames under TCG: its socket's queue overflows). The
    scenario's recorder starts after candump and stops before it, so its ECU frames are one
    unbroken stretch of candump's, in the order they were on the bus."""
    import can

    dumped = [(frame_id, data) for _, frame_id, data in candump_frames(runs / "ecu_frames.log")]
    with can.BLFReader(runs / "default/bus.blf") as r:
        blf = [(m.arbitration_id, bytes(m.data)) for m in r]
    with can.ASCReader(runs / "default/bus.asc") as r:
        asc = [(m.arbitration_id, bytes(m.data)) for m in r]
    assert blf == asc and len(blf) > 1000
    ecu = [f for f in blf if f[0] & ECU_MASK == ECU_IDS]
    assert len(ecu) > 300
    start = dumped.index(ecu[0])
    assert dumped[start:start + len(ecu)] == ecu
    # The engine's and the bench's frames are there too, as they were on the bus.
    ids = {f[0] for f in blf}
    assert {0x100, 0x101, 0x200, 0x201, 0x202} <= ids and any(i >= 0x300 for i in ids), sorted(map(hex, ids))


def test_run_mf4_bus_logging_decodes_the_map_of_the_scenario_csv(runs: Path) -> None:
    """asammdf's bus-logging extraction with configs/engine.dbc against the scenario's own decoding
    (scenario.csv). In lock-step every cycle's ENG_Intake lands before the tick that reads it, so the
    two give the same sequence of MAP values."""
    from asammdf import MDF

    folder = runs / "lockstep"
    with MDF(folder / "run.mf4") as mdf:
        assert "airpath.p_im" in mdf.channels_db and "w0.execution" in mdf.channels_db
        decoded = mdf.extract_bus_logging({"CAN": [(str(ROOT / "configs/engine.dbc"), 0)]})
    with decoded:
        from_mdf = [round(v, 2) for v in decoded.get("MAP").samples]
    with (folder / "scenario.csv").open() as f:
        rows = list(csv.DictReader(f))
    from_csv = [round(float(r["MAP [kPa]"]), 2) for r in rows if r["MAP [kPa]"] != "nan"]

    def runs_of(values: list[float]) -> list[float]:
        return [v for i, v in enumerate(values) if i == 0 or v != values[i - 1]]

    assert len(from_csv) > 200
    mdf_runs, csv_runs = runs_of(from_mdf), runs_of(from_csv)
    assert mdf_runs[:len(csv_runs)] == csv_runs
    assert len(mdf_runs) - len(csv_runs) <= 2  # frames after the last tick


def test_report_html_of_a_scenario_renders_its_verdict_in_chromium(
        runs: Path, render: Callable[[Path], tuple[np.ndarray, str]]) -> None:
    pixels, dom = render(runs / "lockstep/report.html")
    assert pixels.std() > 0.01, "a blank screenshot"
    assert "<title>hilsim run: part load at 2500 rpm: PASS</title>" in dom
    assert re.search(r"Verdict: <span[^>]*>PASS</span>", dom) and "lambda at part load" in dom
    assert "CAN on vcan0" in dom and "scenario.png" in dom
