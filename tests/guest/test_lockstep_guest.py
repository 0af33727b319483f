"""Lock-step in the guest, on its real vcan0: the default scenario (tools/main.sh's, the
tip-in) run twice in lock-step (`ecu-stub scenario --lockstep`) passes and gives byte-identical
scenario.csv, outputs.csv and verdicts; a controller written against python-can and the DBC alone (a dozen lines, below)
closes the loop; a silent controller ends the run with exit 1, naming the frame and the tick.
One guest boot runs them all; the tests read what they left. Wall times are printed as
figures, never judged (a guest's speed says nothing). The engine runs on the guest's one CPU
(ENGINE_ON_ONE_CPU, conftest.py): tools/main.sh's layout there."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
InGuest = Callable[..., subprocess.CompletedProcess[str]]  # the fixture in conftest.py
OUT = ROOT / "build/guest_lockstep"
SCENARIO = "configs/scenarios/tip_in_2500rpm.yaml"

# Everything a third-party controller needs: python-can, the DBC, and the checksum the DBC's
# comment defines. It answers each HIL_Tick with the four command frames.
CONTROLLER = """
import sys, can, cantools
db = cantools.database.load_file('configs/engine.dbc')
def crc8(data):  # SAE J1850 over the ID's low byte and bytes 0..6 (the DBC's comment)
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8): crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF
def frame(name, values, n):
    m = db.get_message_by_name(name)
    data = bytearray(m.encode({**values, 'Counter': n % 16, 'Checksum': 0}))
    data[7] = crc8(bytes([m.frame_id & 0xFF]) + bytes(data[:7]))
    return can.Message(arbitration_id=m.frame_id, data=bytes(data), is_extended_id=False)
commands = {'ECU_Airpath': {'ThrottleCmd': 20.0, 'WastegateCmd': 100.0, 'CamIntakeCmd': 0.0, 'CamExhaustCmd': 0.0},
            'ECU_Ignition': {f'SparkAdvCyl{c}': 25.0 for c in range(1, 5)},
            'ECU_Fuel': {f'FuelMassCyl{c}': 15.4 for c in range(1, 5)},
            'BENCH_Dyno': {'SpeedSetpoint': 2500.0, 'LoadTorque': 0.0}}
tick = db.get_message_by_name('HIL_Tick').frame_id
with can.Bus(interface='socketcan', channel='vcan0', can_filters=[{'can_id': tick, 'can_mask': 0x7FF}]) as bus:
    open(sys.argv[1], 'w').close()
    n = 0
    while bus.recv(timeout=60) is not None:
        for name, values in commands.items(): bus.send(frame(name, values, n))
        n += 1
"""

SCRIPT = f"""
set -u
out={OUT}
rm -rf $out && mkdir -p $out
for run in first second; do
  date +%s.%N > $out/$run.wall
  .venv/bin/ecu-stub scenario {SCENARIO} --lockstep --emulated --sim-set "$HILSIM_ENGINE_ON_ONE_CPU" --out $out/$run \\
    > $out/$run.txt 2>&1
  echo $? > $out/$run.rc
  date +%s.%N >> $out/$run.wall
done
{sys.executable} build/guest_lockstep_controller.py $out/controller.ready > $out/controller.txt 2>&1 & ctl=$!
for i in $(seq 600); do [ -e $out/controller.ready ] && break; sleep 0.1; done
build/hilsim run configs/engine_can.yaml --mode lockstep --duration 0.5 --set "$HILSIM_ENGINE_ON_ONE_CPU" --out $out/own \\
  > $out/own.txt 2>&1
echo $? > $out/own.rc
kill $ctl 2>/dev/null
build/hilsim run configs/engine_can.yaml --mode lockstep --duration 0.1 --set can.lockstep_timeout_s=0.5 \\
  --set "$HILSIM_ENGINE_ON_ONE_CPU" --out $out/silent > $out/silent.txt 2>&1
echo $? > $out/silent.rc
true
"""


@pytest.fixture(scope="module")
def runs(in_guest: InGuest) -> Path:
    (ROOT / "build/guest_lockstep_controller.py").write_text(CONTROLLER)
    r = in_guest("bash", "-c", SCRIPT, timeout_s=1500, suite="lock-step")
    assert r.returncode == 0, r.stdout + r.stderr
    return OUT


def test_the_default_scenario_passes_in_lock_step_twice_with_identical_files(runs: Path) -> None:
    for run in ("first", "second"):
        assert (runs / f"{run}.rc").read_text().strip() == "0", (runs / f"{run}.txt").read_text()
        start, end = (float(t) for t in (runs / f"{run}.wall").read_text().split())
        print(f"lock-step {SCENARIO} in the guest, run {run}: {end - start:.1f} s wall")
    for name in ("scenario.csv", "sim/outputs.csv", "verdict.txt"):
        first, second = (runs / "first" / name).read_bytes(), (runs / "second" / name).read_bytes()
        assert first == second, name
    report = json.loads((runs / "first/sim/report.json").read_text())
    assert report["mode"] == "lockstep" and report["end"] == "completed"
    for rx in report["can"]["receive"]:  # every tick answered, nothing timed out
        assert rx["timeouts"] == 0 and rx["failsafe_entries"] == 0, rx


def test_the_readme_shows_the_verdict_the_main_job_gives(runs: Path) -> None:
    """README.md's sample of tools/main.sh's verdict is this run's (main.sh runs the same scenario the same way in
    the guest: lock-step, one CPU), line for line, so that its figures are never typed by hand."""
    sys.path.insert(0, str(ROOT / "tests/docs"))  # importlib mode: the docs tests' helper, by name
    from doc_pages import between_markers

    sample = between_markers(ROOT / "README.md", "main-job-verdict")
    shown = sample.split("```text\n", 1)[1].rsplit("```", 1)[0].splitlines()
    verdict = (runs / "first/verdict.txt").read_text().splitlines()
    assert shown == verdict[1:], "\n".join(verdict)  # all but the first line, which names the scenario file


def test_a_controller_on_python_can_and_the_dbc_alone_closes_the_loop_in_lock_step(runs: Path) -> None:
    assert (runs / "own.rc").read_text().strip() == "0", (runs / "own.txt").read_text()
    report = json.loads((runs / "own/report.json").read_text())
    ticks = report["steps_done"] // 200  # 10 ms ticks at the 50 us step
    rx = {r["frame"]: r for r in report["can"]["receive"]}
    for name in ("ECU_Airpath", "ECU_Ignition", "ECU_Fuel", "BENCH_Dyno"):
        assert rx[name]["accepted"] == ticks and rx[name]["timeouts"] == 0, rx[name]
    outputs = {p["name"]: p["final_outputs"] for p in report["partitions"]}
    # Its 20 % throttle, not the run config's 12 %: the throttle follows the command within its lag.
    assert abs(outputs["airpath"]["airpath.throttle"]["value"] - 20.0) < 1.0, outputs["airpath"]["airpath.throttle"]


def test_a_silent_controller_ends_a_lock_step_run_naming_the_frame_and_the_tick(runs: Path) -> None:
    text = (runs / "silent.txt").read_text()
    assert (runs / "silent.rc").read_text().strip() == "1", text
    assert "no ECU_Airpath (0x200) within 0.5 s of the tick at t = 0.000 s (step 0)" in text, text
