"""The simulator on a real vcan0 in the guest, checked with the tools a
bench engineer would use: candump captures, `cantools decode` decodes with
the same DBC, cansend injects bad frames. One guest boot runs five
simulator runs (as fast as possible; real time x0.05 with no ECU; real time
x0.05 with a small ECU and bad frames; a user's FMU as the plant, in closed
loop in lock-step with a controller that speaks only CAN; the same for 0.3 s
with faults on the controller's frames), the tests then read what they left,
and write run.mf4 from them on the host. The engine runs on the guest's one
CPU (ENGINE_ON_ONE_CPU, conftest.py)."""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

import cantools
import numpy as np
import pytest
from asammdf import MDF

from ecu_stub.cli import main
from ecu_stub.files.lcm_log import read_log

ROOT = Path(__file__).resolve().parents[2]
InGuest = Callable[..., subprocess.CompletedProcess[str]]  # the fixture in conftest.py
DBC = ROOT / "configs/engine.dbc"
CONFIG = "configs/engine_can.yaml"
FMU = Path(os.environ.get("HILSIM_BUILD_DIR", ROOT / "build")) / "tests/fmus/fmi2/Manifold.fmu"
# Real-time runs go at x0.05 with a 100 us step, where even the qemu fallback
# (TCG, several times slower than the host) keeps its deadlines.
FACTOR = 0.05
SLOW = f"--realtime-factor {FACTOR} --set executive.communication_step_s=1e-4 --set solver.step_s=1e-4"

# A minimal ECU for the bad-frame run: valid commands every 10 ms of
# simulated time (argv[3] wall seconds), counters rolling.
ECU = """
import sys, time, can
from ecu_stub.bus.frames import FrameCodec
codec = FrameCodec('configs/engine.dbc')
commands = {
    'ECU_Airpath': {'ThrottleCmd': 12.0, 'WastegateCmd': 100.0, 'CamIntakeCmd': 0.0, 'CamExhaustCmd': 0.0},
    'ECU_Ignition': {f'SparkAdvCyl{c}': 25.0 for c in range(1, 5)},
    'ECU_Fuel': {f'FuelMassCyl{c}': 15.4 for c in range(1, 5)},
}
with can.Bus(interface='socketcan', channel='vcan0') as bus:
    open(sys.argv[2], 'w').close()  # ready: imports take seconds in a guest
    start, n = time.monotonic(), 0
    while time.monotonic() - start < float(sys.argv[1]):
        for name, values in commands.items():
            m = codec.db.get_message_by_name(name)
            bus.send(can.Message(arbitration_id=m.frame_id, data=codec.encode(name, values, n), is_extended_id=False))
        n += 1
        time.sleep(max(0.0, start + n * float(sys.argv[3]) - time.monotonic()))
"""

# The user's own plant: the Manifold test FMU (tests/fmus/manifold.c) as the
# only partition, its ports bound to the DBC like the engine's, run with
# CVODE, in lock-step (so that what the test asserts does not hang on how
# fast the guest answers). Its controller speaks only CAN: on each
# ENG_Intake frame (10 ms) an integral law moves ThrottleCmd to hold MAP at
# TARGET_KPA and answers with ECU_Airpath.
FMU_DIR = ROOT / "build/guest_fmu"
TARGET_KPA, KI = 60.0, 13.0  # %/(kPa s): settles in ~0.8 s through the FMU's 50 ms filling lag
FMU_CONFIG = """
run: {{duration_s: 1.5, mode: realtime}}
model:
  name: system
  components:
    - {{name: manifold, fmu: {fmu}}}
executive: {{communication_step_s: 0.001}}
solver: {{method: cvode_bdf, step_s: 0.001}}
can: {{enabled: true, interface: vcan0, bindings: bindings.yaml}}
logging: {{enabled: false}}
inputs: {{manifold.throttle_cmd: 0.0, manifold.wastegate_cmd: 100.0, manifold.cam_in_cmd: 0.0,
         manifold.cam_ex_cmd: 0.0}}
"""
FMU_BINDINGS = """
dbc: {dbc}
transmit:
  ENG_Intake: {{MAP: manifold.map, BoostPressure: manifold.boost_pressure, MAF: manifold.maf}}
  ENG_Status: {{SimTime: bridge.sim_time, OverrunCount: bridge.overruns, FailsafeActive: bridge.failsafe_active,
              FaultActive: bridge.fault_active}}
  HIL_Tick: {{SimTime: bridge.sim_time}}
receive:
  ECU_Airpath:
    timeout_ms: 50
    signals:
      ThrottleCmd: {{input: manifold.throttle_cmd, failsafe: 0.0}}
      WastegateCmd: {{input: manifold.wastegate_cmd, failsafe: 100.0}}
      CamIntakeCmd: {{input: manifold.cam_in_cmd, failsafe: 0.0}}
      CamExhaustCmd: {{input: manifold.cam_ex_cmd, failsafe: 0.0}}
"""
CONTROLLER = """
import sys, can
from ecu_stub.bus.frames import FrameCodec
codec = FrameCodec('configs/engine.dbc')
intake = codec.db.get_message_by_name('ENG_Intake').frame_id
airpath = codec.db.get_message_by_name('ECU_Airpath').frame_id
target_kpa, ki, dt = float(sys.argv[1]), float(sys.argv[2]), 0.010  # ENG_Intake's cycle, simulated s
throttle, n, timeout = 0.0, 0, 120.0  # until the simulator's first frame, then 5 s of silence ends it
with can.Bus(interface='socketcan', channel='vcan0', can_filters=[{'can_id': intake, 'can_mask': 0x7FF}]) as bus:
    open(sys.argv[3], 'w').close()
    while (msg := bus.recv(timeout=timeout)) is not None:
        timeout = 5.0
        d = codec.decode(msg.arbitration_id, msg.data)
        throttle = min(100.0, max(0.0, throttle + ki * (target_kpa - d.values['MAP']) * dt))
        values = {'ThrottleCmd': throttle, 'WastegateCmd': 100.0, 'CamIntakeCmd': 10.0, 'CamExhaustCmd': 5.0}
        bus.send(can.Message(arbitration_id=airpath, data=codec.encode('ECU_Airpath', values, n), is_extended_id=False))
        n += 1
"""

# Faults on the controller's ECU_Airpath (10 ms cycle, 50 ms timeout) on its way in, in lock-step
# at 1 ms: each answer counts at its tick, so what the bridge's checks count is exact.
RX_FAULTS = ("[{at_s: 0.05, until_s: 0.12, frame: ECU_Airpath, kind: drop}, "
             "{at_s: 0.15, until_s: 0.17, frame: ECU_Airpath, kind: bad_checksum}, "
             "{at_s: 0.2, until_s: 0.22, frame: ECU_Airpath, kind: frozen_counter}, "
             "{at_s: 0.25, until_s: 0.27, frame: ECU_Airpath, kind: delay, cycles: 1}]")

SCRIPT = f"""
set -u
out=build/guest_can
rm -rf $out && mkdir -p $out
run() {{  # NAME CONFIG ARGS...: candump around one simulator run
  name=$1; config=$2; shift 2
  candump -L vcan0 > $out/$name.log & dump=$!
  sleep 0.3
  build/hilsim run $config --out $out/$name "$@" > $out/$name.txt 2>&1
  echo $? > $out/$name.rc
  sleep 0.3; kill $dump
}}
run afap {CONFIG} --mode afap --duration 0.3 --set "$HILSIM_ENGINE_ON_ONE_CPU"
run silent {CONFIG} {SLOW} --duration 0.5 --set "$HILSIM_ENGINE_ON_ONE_CPU"
{sys.executable} build/guest_can_ecu.py 120 $out/ecu.ready {0.010 / FACTOR} & ecu=$!
for i in $(seq 300); do [ -e $out/ecu.ready ] && break; sleep 0.1; done
(sleep 5; cansend vcan0 200#0011; cansend vcan0 201#0000000000000000; cansend vcan0 202#R
 cansend vcan0 7FF#DEADBEEF; cansend vcan0 12345678#00) &
run bad_frames {CONFIG} {SLOW} --duration 0.4 --set "$HILSIM_ENGINE_ON_ONE_CPU"
kill $ecu 2>/dev/null
{sys.executable} {FMU_DIR}/controller.py {TARGET_KPA} {KI} $out/controller.ready > $out/controller.txt 2>&1 & ctl=$!
for i in $(seq 300); do [ -e $out/controller.ready ] && break; sleep 0.1; done
run fmu {FMU_DIR}/manifold.yaml --mode lockstep
wait $ctl; echo $? > $out/controller.rc
{sys.executable} {FMU_DIR}/controller.py {TARGET_KPA} {KI} $out/controller2.ready > $out/controller2.txt 2>&1 & ctl=$!
for i in $(seq 300); do [ -e $out/controller2.ready ] && break; sleep 0.1; done
run rx_faults {FMU_DIR}/manifold.yaml --mode lockstep --duration 0.3 --set logging.enabled=true --set "can.faults={RX_FAULTS}"
wait $ctl; echo $? > $out/controller2.rc
true
"""

OUT = ROOT / "build/guest_can"


@pytest.fixture(scope="module")
def guest_runs(in_guest: InGuest) -> Path:
    (ROOT / "build/guest_can_ecu.py").write_text(ECU)
    FMU_DIR.mkdir(parents=True, exist_ok=True)
    (FMU_DIR / "controller.py").write_text(CONTROLLER)
    (FMU_DIR / "manifold.yaml").write_text(FMU_CONFIG.format(fmu=FMU))
    (FMU_DIR / "bindings.yaml").write_text(FMU_BINDINGS.format(dbc=os.path.relpath(DBC, FMU_DIR)))
    r = in_guest("bash", "-c", SCRIPT, timeout_s=600, suite="simulator on vcan0")
    assert r.returncode == 0, r.stdout + r.stderr
    for controller in ("controller", "controller2"):
        assert (OUT / f"{controller}.rc").read_text().strip() == "0", (OUT / f"{controller}.txt").read_text()
    for name in ("afap", "silent", "bad_frames", "fmu", "rx_faults"):
        rc = (OUT / f"{name}.rc").read_text().strip()
        assert rc == "0", (OUT / f"{name}.txt").read_text()
    return OUT


def decoded_frames(log: Path) -> list[tuple[float, str, dict[str, float]]]:
    """candump -L log -> `cantools decode` -> (time, frame, signals)."""
    r = subprocess.run([sys.executable, "-m", "cantools", "decode", "--single-line", str(DBC)],
                       input=log.read_text(), capture_output=True, text=True, check=True)
    frames = []
    for line in r.stdout.splitlines():
        m = re.match(r"\((\d+\.\d+)\) vcan0 \w+#\w* :: (\w+)\((.*)\)$", line)
        if not m:
            continue
        values = {k: float(v) for k, v in re.findall(r"(\w+): (-?[\d.]+(?:e[-+]?\d+)?)", m.group(3))}
        frames.append((float(m.group(1)), m.group(2), values))
    return frames


def report(run: Path) -> dict:
    return json.loads((run / "report.json").read_text())


def test_frames_decoded_by_cantools_carry_the_outputs_of_their_step(guest_runs: Path) -> None:
    rep = report(guest_runs / "afap")
    h = rep["communication_step_s"]
    db = cantools.database.load_file(str(DBC))
    header = (guest_runs / "afap/outputs.csv").read_text().splitlines()[0].split(",")
    rows = {round(float(line.split(",")[0]) / h): [float(x) for x in line.split(",")]
            for line in (guest_runs / "afap/outputs.csv").read_text().splitlines()[1:]}
    by_frame: dict[str, list[dict[str, float]]] = defaultdict(list)
    for _, name, values in decoded_frames(guest_runs / "afap.log"):
        by_frame[name].append(values)
    checked = 0
    for tx in rep["can"]["transmit"]:
        frames = by_frame[tx["frame"]]
        period = round(tx["cycle_ms"] * 1e-3 / h)
        assert len(frames) == tx["sent"] == -(-rep["steps_done"] // period), tx["frame"]
        message = db.get_message_by_name(tx["frame"])
        for j, values in enumerate(frames):
            assert values["Counter"] == j % 16
            k = j * period
            for s in tx["signals"]:
                signal = message.get_signal_by_name(s["signal"])
                if s["source"] == "bridge.sim_time":
                    want = k * h
                elif s["source"].startswith("bridge."):
                    continue
                else:
                    column = next(i for i, c in enumerate(header) if c.startswith(s["source"] + " ["))
                    want = rows[k][column] * s["scale"] + s["offset"]
                want = min(max(want, signal.minimum), signal.maximum)
                assert abs(values[s["signal"]] - want) <= signal.scale / 2 * (1 + 1e-6) + 1e-9, (tx["frame"], j, s)
                checked += 1
    assert checked > 200


def test_frames_are_phase_locked_to_the_step_counter_in_real_time(guest_runs: Path) -> None:
    """Checked from the frames themselves, not the guest's clock (whose pace under TCG says nothing):
    every frame of its cycle is there, in order (the rolling counter steps by one), and ENG_Status
    carries the simulated time of exactly one cycle after the one before. The gaps between candump
    timestamps are printed as figures."""
    db = cantools.database.load_file(str(DBC))
    frames: dict[str, list[tuple[float, dict[str, float]]]] = defaultdict(list)
    for t, name, values in decoded_frames(guest_runs / "silent.log"):
        frames[name].append((t, values))
    rep = report(guest_runs / "silent")
    h = rep["communication_step_s"]
    for message in db.messages:
        if message.senders != ["HILSIM"]:
            continue
        got = frames[message.name]
        tx = next(f for f in rep["can"]["transmit"] if f["frame"] == message.name)
        period = round(message.cycle_time * 1e-3 / h)
        assert len(got) == tx["sent"], message.name  # candump saw what the bridge sent
        # one per cycle of the steps done, or counted where the I/O thread fell behind
        assert tx["sent"] + tx["queue_full"] + tx["failed"] + rep["can"]["bus"]["ticks_dropped"] >= \
            -(-rep["steps_done"] // period), message.name
        counters = [int(v["Counter"]) for _, v in got]
        assert all((b - a) % 16 == 1 for a, b in zip(counters, counters[1:])), message.name
        gaps = [b[0] - a[0] for a, b in zip(got, got[1:])]
        print(f"{message.name}: {len(got)} frames, candump gap mean {statistics.mean(gaps) * 1e3:.1f} ms, median "
              f"{statistics.median(gaps) * 1e3:.1f} ms (nominal {message.cycle_time / FACTOR:.0f} ms at x{FACTOR:g})")
    # Each ENG_Status frame carries the simulated time of its step: one cycle after the last one sent.
    sim = [v["SimTime"] for _, v in frames["ENG_Status"]]
    cycle_s = db.get_message_by_name("ENG_Status").cycle_time * 1e-3
    # every cycle, unless the I/O thread fell behind and counted the ticks it dropped
    dropped = rep["can"]["bus"]["ticks_dropped"]
    steps = [round((b - a) / cycle_s) for a, b in zip(sim, sim[1:])]
    assert all(abs(b - a - n * cycle_s) <= 0.0005 + 1e-9 for a, b, n in zip(sim, sim[1:], steps)), sim
    assert all(n >= 1 for n in steps) and sum(n - 1 for n in steps) <= dropped, sim
    assert sim[0] <= dropped * cycle_s + 0.0005 and abs(sim[0] / cycle_s - round(sim[0] / cycle_s)) < 0.01, sim


def test_a_silent_ecu_drives_every_command_to_its_failsafe_after_the_timeout(guest_runs: Path) -> None:
    rep = report(guest_runs / "silent")
    for rx in rep["can"]["receive"]:
        assert rx["accepted"] == 0
        assert rx["timeouts"] == 1, rx["frame"]
        assert rx["first_fault"] == "timeout"
        assert rx["timeout_s"] < rx["first_failsafe_s"] <= rx["timeout_s"] + 0.01 + 1e-9
        assert rx["in_failsafe_at_end"]
    outputs = {p["name"]: p["final_outputs"] for p in rep["partitions"]}
    assert outputs["airpath"]["airpath.throttle"]["value"] < 1.0  # closed (fail-safe 0 %), from 12 %
    # Fuel cut at 0.06 s: at most the cycle then under way was injected (15.4 mg), not 0.5 s worth (~160 mg).
    assert outputs["cyl1"]["cyl1.m_injected"]["value"] < 2 * 15.4e-6
    summary = (guest_runs / "silent.txt").read_text()
    assert "first at t = 0.060 s (timeout), still in fail-safe at the end" in summary
    status = [v for _, name, v in decoded_frames(guest_runs / "silent.log") if name == "ENG_Status"]
    assert [s["FailsafeActive"] for s in status][:1] == [0.0] and status[-1]["FailsafeActive"] == 1.0


def test_bad_frames_from_cansend_are_counted_and_harmless(guest_runs: Path) -> None:
    rep = report(guest_runs / "bad_frames")
    assert rep["end"] == "completed" and rep["steps_done"] == rep["steps_planned"]
    rx = {r["frame"]: r for r in rep["can"]["receive"]}
    assert rx["ECU_Airpath"]["wrong_length"] == 1      # 200#0011
    assert rx["ECU_Ignition"]["bad_checksum"] == 1     # 201#00...
    for name in ("ECU_Airpath", "ECU_Ignition"):
        assert rx[name]["failsafe_entries"] == 1, name
        assert not rx[name]["in_failsafe_at_end"], name  # the ECU's next frame restored it
    assert rx["ECU_Fuel"]["failsafe_entries"] == 0
    for name in ("ECU_Airpath", "ECU_Ignition", "ECU_Fuel"):  # no bench here: BENCH_Dyno times out and holds
        assert rx[name]["timeouts"] == 0 and rx[name]["accepted"] > 10, rx[name]
    # RTR, foreign and extended frames never reach the bridge: the kernel filters them.
    assert rep["can"]["bus"]["unexpected_frames"] == 0
    assert rep["can"]["bus"]["kernel_drops"] == 0


def test_an_fmu_partition_closes_the_loop_with_a_controller_over_can(guest_runs: Path) -> None:
    """The FMU's outputs go out on ENG_Intake, the controller's ECU_Airpath comes back to its inputs
    (in lock-step: every tick answered): MAP reaches the controller's target only if the throttle
    command reaches the FMU in the right unit (without the loop it would fall from 101 kPa to the
    closed-throttle 25 kPa)."""
    rep = report(guest_runs / "fmu")
    assert rep["end"] == "completed" and rep["steps_done"] == rep["steps_planned"] == 1500
    assert rep["mode"] == "lockstep"
    rx = {r["frame"]: r for r in rep["can"]["receive"]}["ECU_Airpath"]
    assert rx["accepted"] == 150 and rx["timeouts"] == 0 and rx["failsafe_entries"] == 0, rx
    assert [s["input"] for s in rx["signals"]][:1] == ["manifold.throttle_cmd"], rx["signals"]
    with (guest_runs / "fmu/outputs.csv").open() as f:
        rows = list(csv.reader(f))
    column = rows[0].index("manifold/manifold.map [Pa]")
    t = np.array([float(r[0]) for r in rows[1:]])
    map_kpa = np.array([float(r[column]) for r in rows[1:]]) / 1e3
    assert map_kpa[0] > 95.0  # ambient at the start
    assert np.all(np.abs(map_kpa[t >= 1.1] - TARGET_KPA) < 0.5), map_kpa[t >= 1.1]
    frames = decoded_frames(guest_runs / "fmu.log")
    throttle = [v["ThrottleCmd"] for _, name, v in frames if name == "ECU_Airpath"]
    # The FMU's steady state at 60 kPa: (60 / 101.325 - f_closed) / (1 - f_closed) = 45.6 % open.
    assert abs(throttle[-1] - (TARGET_KPA / 101.325 - 0.25) / 0.75 * 100) < 0.5, throttle[-10:]
    sent = [v["MAP"] for _, name, v in frames if name == "ENG_Intake"]
    assert len(sent) == 150 and abs(sent[-1] - map_kpa[-1]) < 0.5, sent[-5:]


def test_faults_on_the_controllers_frames_act_at_their_ticks_and_the_checks_count_them(guest_runs: Path) -> None:
    """Dropped for 70 ms: silent past its timeout at 0.1 s; two with their checksum broken; a
    counter frozen for two frames (and the jump when it comes back); one cycle late for two (the
    repeat at the start, the skip at the end): every count exact, as on the in-memory bus."""
    rep = report(guest_runs / "rx_faults")
    assert rep["end"] == "completed" and rep["steps_done"] == 300
    rx = {r["frame"]: r for r in rep["can"]["receive"]}["ECU_Airpath"]
    assert (rx["accepted"], rx["timeouts"], rx["bad_checksum"], rx["counter_jumps"], rx["failsafe_entries"]) == \
        (16, 1, 2, 5, 5), rx
    assert rx["first_fault"] == "timeout" and abs(rx["first_failsafe_s"] - 0.1) < 1e-9 and not rx["in_failsafe_at_end"]
    assert [f["applied"] for f in rep["can"]["faults"]] == [7, 2, 2, 2]
    # On the bus the controller's frames were whole: every one answered a tick, counters in step.
    sent = [v for _, name, v in decoded_frames(guest_runs / "rx_faults.log") if name == "ECU_Airpath"]
    assert len(sent) == 30 and all((b["Counter"] - a["Counter"]) % 16 == 1 for a, b in zip(sent, sent[1:]))
    events = read_log(guest_runs / "rx_faults").channels["HILSIM_EVENTS"].messages
    assert [round(m.t_s, 3) for m in events if m.kind == "fault_inserted"] == [0.05, 0.15, 0.2, 0.25]


def candump_frames(log: Path) -> list[tuple[int, bytes]]:
    """candump -L's data frames: (ID, bytes); remote frames left out."""
    out = []
    for line in log.read_text().splitlines():
        ident, _, data = line.split()[2].partition("#")
        if not data.startswith("R"):
            out.append((int(ident, 16), bytes.fromhex(data)))
    return out


@pytest.mark.parametrize("name", ["afap", "bad_frames", "rx_faults"])
def test_a_plain_run_logs_its_bus_and_run_mf4_holds_it(guest_runs: Path, tmp_path: Path, name: str) -> None:
    """The bridge's frames in the LCM log (HILSIM_CAN) are those candump saw: each sent one, and
    each received one of an ID it binds (the kernel filters the others) as it came off the bus, a
    cansend frame of the wrong length or the frames its faults then broke included. `ecu-stub mdf`
    makes them run.mf4's bus logging, Tx and Rx from the simulator's side, at simulated time."""
    rep = report(guest_runs / name)
    sent_ids = {int(f["id"], 16) for f in rep["can"]["transmit"]}
    bound_ids = {int(f["id"], 16) for f in rep["can"]["receive"]}
    log = read_log(guest_runs / name).channels["HILSIM_CAN"]
    assert log.gaps == [] and log.dropped == 0
    frames = log.messages
    on_bus = candump_frames(guest_runs / f"{name}.log")
    sent = [(m.id, bytes(m.data[:m.length])) for m in frames if m.transmitted]
    assert sent == [f for f in on_bus if f[0] in sent_ids], name
    # The ECU of the bad-frame run sends before the bridge opens its socket and after it stops
    # reading: what it received is a stretch of what candump saw, in its order.
    received = [(m.id, bytes(m.data[:m.length])) for m in frames if not m.transmitted]
    bound = [f for f in on_bus if f[0] in bound_ids]
    assert any(bound[i:i + len(received)] == received for i in range(len(bound) - len(received) + 1)), name
    assert name == "bad_frames" or received == bound  # the lock-step controller answers within the run
    assert len(frames) > 50 and any(not m.transmitted for m in frames) == (name != "afap")
    folder = tmp_path / name
    shutil.copytree(guest_runs / name, folder)
    assert main(["mdf", str(folder), "--dbc", str(DBC)]) == 0
    with MDF(folder / "run.mf4") as mdf:
        raw = mdf.get("CAN_DataFrame")
        order = np.argsort([m.t_s for m in frames], kind="stable")
        assert list(raw.samples["CAN_DataFrame.ID"]) == [frames[i].id for i in order]
        assert [bytes(b[:n]) for b, n in zip(raw.samples["CAN_DataFrame.DataBytes"],
                                             raw.samples["CAN_DataFrame.DataLength"])] == \
            [bytes(frames[i].data[:frames[i].length]) for i in order]
        assert list(raw.samples["CAN_DataFrame.Dir"]) == [int(frames[i].transmitted) for i in order]
        assert raw.timestamps == pytest.approx(sorted(m.t_s for m in frames))
        assert raw.source.name == rep["can"]["interface"] == "vcan0"
