"""The scenario Runner from its parts, on python-can's in-memory virtual bus: a stand-in simulator
(a thread sending the engine frames, then writing its report) in place of hilsim on a vcan, so
that the bench, the recorder, the stub ECU and the verdict run on this host."""

from __future__ import annotations

import json
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

import can
import pytest

from ecu_stub.bus.frames import FrameCodec
from ecu_stub.scenario.assertions import DtcNotSet, Within
from ecu_stub.scenario.runner import Process, Runner, Simulator
from ecu_stub.scenario.schema import Profile, Scenario

ROOT = Path(__file__).resolve().parents[2]
CODEC = FrameCodec(ROOT / "configs/engine.dbc")
# A warm engine at part load, held: what the ECU needs to run its laws and its diagnostics.
ENGINE = {"ENG_Speed": {"EngineSpeed": 2500.0, "CrankAngle": 0.0},
          "ENG_Torque": {"TorqueBrake": 60.0, "TorqueIndicated": 70.0, "TorqueBrakeInst": 60.0},
          "ENG_Intake": {"MAP": 60.0, "BoostPressure": 101.0, "MAF": 15.0},
          "ENG_Lambda": {"Lambda": 1.0, "AFR": 14.7, "TurboSpeed": 20000.0},
          "ENG_Exhaust": {"ExhaustPressure": 105.0, "ExhaustTemp": 600.0, "IntakeAirTemp": 30.0}}


@dataclass
class EngineThread:
    """The stand-in's process: the engine frames each 10 ms for `cycles`, then its report."""

    bus: can.BusABC
    out: Path
    cycles: int
    returncode: int | None = None
    stop: threading.Event = field(default_factory=threading.Event)

    def __post_init__(self) -> None:
        self.thread = threading.Thread(target=self._run)
        self.thread.start()

    def _run(self) -> None:
        start = time.monotonic()
        for n in range(self.cycles):
            if self.stop.is_set():
                break
            for name, values in ENGINE.items():
                m = CODEC.db.get_message_by_name(name)
                self.bus.send(can.Message(arbitration_id=m.frame_id, is_extended_id=False,
                                          data=CODEC.encode(name, values, n)))
            time.sleep(max(0.0, start + (n + 1) * 0.010 - time.monotonic()))
        self.bus.shutdown()
        (self.out / "report.json").write_text(json.dumps({"end": "completed", "steps_done": self.cycles,
                                                          "sim_time_s": self.cycles * 0.010, "workers": []}))
        self.returncode = 0

    def poll(self) -> int | None:
        return self.returncode

    def kill(self) -> None:
        self.stop.set()

    def wait(self) -> int:
        self.thread.join()
        assert self.returncode is not None
        return self.returncode


@dataclass(frozen=True)
class StandIn(Simulator):
    open_bus: object = None

    def check(self) -> None:
        pass  # no config to check

    def start(self, out: Path, stdout: IO[str], pace: list[str]) -> Process:
        return EngineThread(self.open_bus(), out, round(self.scenario.duration_s / 0.010))  # type: ignore[operator]


def stand_in_scenario(tmp_path: Path) -> Scenario:
    flat = Profile((0.0,), (20.0,))
    return Scenario(tmp_path / "s.yaml", "stand-in", tmp_path / "engine.yaml", ROOT / "configs/ecu/ecu_stub.yaml",
                    0.6, flat, Profile((0.0,), (2500.0,)), flat,
                    [Within("lambda", "Lambda", 0.2, 0.5, 0.99, 1.01), DtcNotSet("clean", ("MISFIRE",), 0.2, 0.5)])


def test_a_scenario_runs_on_the_virtual_bus_with_a_stand_in_simulator(tmp_path: Path) -> None:
    channel = f"runner-{uuid.uuid4().hex[:8]}"

    def open_bus() -> can.BusABC:
        return can.Bus(interface="virtual", channel=channel)

    scenario = stand_in_scenario(tmp_path)
    runner = Runner(scenario, CODEC, tmp_path / "out", simulator=StandIn(Path("hilsim"), scenario, open_bus=open_bus),
                    open_bus=open_bus)
    result = runner.run()
    assert [(o.name, o.passed) for o in result.outcomes] == [
        ("simulator run", True), ("ECU watchdog", True), ("lambda", True), ("clean", True)], result.outcomes
    # The bench's frames and the ECU's commands went over the bus, and the recorder has them.
    names = {CODEC.db.get_message_by_frame_id(m.arbitration_id).name for m in result.frames}
    assert {"BENCH_Pedal", "BENCH_Dyno", "ECU_Airpath", "ECU_Fuel", "ECU_Diag", "ENG_Speed"} <= names
    assert result.recording.column("PedalPos")[-1] == 20.0
    assert any("engine frames seen: running" in line for line in result.ecu_log)


@dataclass(frozen=True)
class Unstartable(StandIn):
    def start(self, out: Path, stdout: IO[str], pace: list[str]) -> Process:
        raise OSError("the simulator could not start")


def test_a_run_that_ends_before_its_simulator_starts_leaves_no_bus_open(tmp_path: Path) -> None:
    """Every bus of a lock-step run, the tick clock's included, is shut down whatever ends the run
    (a campaign's Ctrl-C stops a run there): python-can says so of each it finds open."""
    channel, opened = f"runner-{uuid.uuid4().hex[:8]}", []

    def open_bus() -> can.BusABC:
        opened.append(can.Bus(interface="virtual", channel=channel))
        return opened[-1]

    scenario = stand_in_scenario(tmp_path)
    runner = Runner(scenario, CODEC, tmp_path / "out", simulator=Unstartable(Path("hilsim"), scenario),
                    open_bus=open_bus, lockstep=True)
    with pytest.raises(OSError, match="could not start"):
        runner.run()
    assert len(opened) == 4 and all(bus._is_shutdown for bus in opened)  # noqa: SLF001 - python-can's own flag
