"""A scenario run, from its parts: the simulator (a child process on the bus), the bench (the
scenario's profiles as BENCH frames), the recorder (every frame, decoded after the run), the stub
ECU, all on buses that `open_bus` gives, so that a run can go over SocketCAN or over python-can's
in-memory virtual bus (a test's stand-in simulator). Paced, the parts run on a period scaled by
the real-time factor; in lock-step, on each HIL_Tick."""

from __future__ import annotations

import math
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Protocol

import can

from ..bus.frames import FrameCodec
from ..bus.lockstep import SentFrames, TickClock, send
from ..bus.sim_clock import SimClock
from ..bus.tasks import raise_to_fifo, run_on_ticks, run_periodic
from ..bus.view import is_data_frame
from ..common.errors import ConfigError
from ..common.run_folder import RunFolderError, load_report
from ..ecu.calibration import Calibration
from ..ecu.node import EcuNode
from .judge import judge
from .recording import decode_recording, internal_values
from .result import RunResult
from .schema import Scenario

BENCH_PERIOD_S = 0.010  # the BENCH frames' GenMsgCycleTime
# Lock-step: how long (wall) the recorder waits for the bench's and the ECU's frames to come back
# (milliseconds even under TCG). A frame that never does never reached the simulator either, which
# ends the run at its own can.lockstep_timeout_s; the ECU log says how many.
SENT_FRAMES_TIMEOUT_S = 10.0


class Process(Protocol):
    """What the runner needs of the simulator's process (subprocess.Popen, or a test's stand-in)."""

    returncode: int | None

    def poll(self) -> int | None: ...
    def kill(self) -> None: ...
    def wait(self) -> int: ...


class Deadline:
    """A process given `timeout_s` of wall time (0: no limit): killed once past it."""

    def __init__(self, proc: Process, timeout_s: float) -> None:
        self.proc = proc
        self.at = time.monotonic() + timeout_s if timeout_s else math.inf
        self.killed = False

    def ended(self) -> bool:
        """Whether the process has ended, by itself or killed here now that its time is up."""
        if self.proc.poll() is not None:
            return True
        if time.monotonic() > self.at:
            self.proc.kill()
            self.proc.wait()
            self.killed = True
            return True
        return False


@dataclass(frozen=True)
class Simulator:
    """hilsim as a scenario runs it: its config checked, then started on the bus."""

    hilsim: Path
    scenario: Scenario
    settings: tuple[str, ...] = ()  # the user's `--sim-set`
    channel: str = ""

    def simulator_settings(self) -> list[str]:
        """The scenario's own, then the user's `--sim-set` (the last of one key wins)."""
        s = self.scenario
        own = [f"run.initial_state={s.initial_state.resolve()}"] if s.initial_state else []
        if s.has_faults:
            own.append(f"can.faults_file={s.file.resolve()}")
        return [*own, *self.settings]

    def _sets(self) -> list[str]:
        return [a for kv in self.simulator_settings() for a in ("--set", kv)]

    def check(self) -> None:
        """The simulator reads its config, the scenario's faults included, and says what is wrong
        (file, line, key) before any bus is opened: raises ConfigError with its words."""
        r = subprocess.run([str(self.hilsim), "run", str(self.scenario.simulator_config), "--check", *self._sets()],
                           capture_output=True, text=True, timeout=120)
        if r.returncode != 0:
            raise ConfigError((r.stderr or r.stdout).strip().removeprefix("hilsim: configuration error: "))

    def start(self, out: Path, stdout: IO[str], pace: list[str]) -> Process:
        return subprocess.Popen([str(self.hilsim), "run", str(self.scenario.simulator_config), "--duration",
                                 repr(self.scenario.duration_s), *pace, "--can-interface", self.channel, "--out",
                                 str(out), *self._sets()], stdout=stdout, stderr=subprocess.STDOUT)


@dataclass
class Bench:
    """The dynamometer and the pedal: the scenario's profiles at the bus's simulated time."""

    scenario: Scenario
    codec: FrameCodec
    bus: can.BusABC
    clock: SimClock
    sent: SentFrames | None
    counter: int = 0

    def step(self, now: float) -> None:
        s, t = self.scenario, self.clock.t_s
        for name, values in (("BENCH_Dyno", {"SpeedSetpoint": s.speed(t), "LoadTorque": s.load_torque(t)}),
                             ("BENCH_Pedal", {"PedalPos": s.pedal(t)})):
            m = self.codec.db.get_message_by_name(name)
            send(self.bus, can.Message(arbitration_id=m.frame_id, is_extended_id=False,
                                       data=self.codec.encode(name, values, self.counter)), self.sent)
        self.counter = (self.counter + 1) & 0x0F


@dataclass
class Recorder:
    """Every data frame as received (raw while running, decoded after the run), the clock fed
    from them, and at each task the row it will be decoded into, with the ECU's internals."""

    bus: can.BusABC
    clock: SimClock
    ecu: EcuNode
    frames: list[can.Message] = field(default_factory=list)  # the bus files and the recording
    ticks: list[tuple[float, int, list[float]]] = field(default_factory=list)

    def keep(self, msg: can.Message) -> None:
        if is_data_frame(msg):
            self.frames.append(msg)
            self.clock.raw_frame(msg.arbitration_id, bytes(msg.data))

    def step(self, now: float) -> None:
        while (msg := self.bus.recv(timeout=0)) is not None:
            self.keep(msg)
        if self.clock.started:
            self.ticks.append((self.clock.t_s, len(self.frames), internal_values(self.ecu)))


def socketcan(channel: str) -> Callable[[], can.BusABC]:
    return lambda: can.Bus(interface="socketcan", channel=channel)


class Runner:
    """`simulator` starts the simulator; `open_bus` opens one bus on the interface it uses (one
    per part: each reads the bus on its own socket)."""

    def __init__(self, scenario: Scenario, codec: FrameCodec, out_dir: Path, *, simulator: Simulator,
                 open_bus: Callable[[], can.BusABC], realtime_factor: float = 1.0, with_ecu: bool = True,
                 priority: int = 0, emulated: bool = False, lockstep: bool = False, timeout_s: float = 0.0) -> None:
        self.s, self.codec, self.out = scenario, codec, out_dir
        self.simulator, self.open_bus = simulator, open_bus
        self.factor, self.with_ecu, self.priority = realtime_factor, with_ecu, priority
        self.emulated, self.lockstep = emulated, lockstep
        self.timeout_s = timeout_s  # wall seconds before the simulator is killed (0: no limit)

    @classmethod
    def on_socketcan(cls, scenario: Scenario, codec: FrameCodec, out_dir: Path, *, channel: str, hilsim: Path,
                     simulator_settings: tuple[str, ...] = (), **options: object) -> Runner:
        """The run `ecu-stub scenario` and a campaign's worker make: hilsim on the SocketCAN `channel`."""
        return cls(scenario, codec, out_dir, simulator=Simulator(hilsim, scenario, simulator_settings, channel),
                   open_bus=socketcan(channel), **options)  # type: ignore[arg-type]

    def check(self) -> Calibration:
        """What the run reads, checked before any folder or bus: the ECU calibration (returned) and
        the simulator's config with the scenario's faults and settings."""
        calibration = Calibration.load(self.s.calibration)
        self.simulator.check()
        return calibration

    def run(self) -> RunResult:
        calibration = self.check()
        self.out.mkdir(parents=True, exist_ok=True)
        log: list[str] = []
        clock = SimClock(self.codec)

        def note(line: str) -> None:
            log.append(f"t = {clock.t_s:8.3f} s  {line}")

        # Each part's bus, the tick clock's too, shut down below whatever ends the run.
        buses = [self.open_bus() for _ in range(4 if self.lockstep else 3)]
        bench_bus, record_bus, ecu_bus = buses[:3]
        try:
            sent = SentFrames() if self.lockstep else None  # what the bench and the ECU sent in this tick
            ecu = EcuNode(ecu_bus, self.codec, calibration, self.factor, note, lockstep=self.lockstep,
                          warm_engine=self.s.initial_state is not None, sim_clock=lambda: clock.t_s, sent=sent)
            bench = Bench(self.s, self.codec, bench_bus, clock, sent)
            recorder = Recorder(record_bus, clock, ecu)
            sim_out = self.out / "sim"
            sim_out.mkdir(exist_ok=True)
            # hilsim clears an earlier run's files only once it is set up: the run is judged on its own.
            (sim_out / "report.json").unlink(missing_ok=True)
            with (sim_out / "stdout.txt").open("w") as stdout:
                ticks = TickClock(buses[3], self.codec) if self.lockstep else None
                pace = ["--mode", "lockstep"] if self.lockstep else ["--realtime-factor", repr(self.factor)]
                proc = self.simulator.start(sim_out, stdout, pace)
                note(f"simulator started: {self.s.simulator_config}")
                watch = Deadline(proc, self.timeout_s)
                if self.priority:
                    note(raise_to_fifo(self.priority))  # after the launch: the simulator must not inherit it
                self._drive(watch, ticks, bench, recorder, ecu, sent, note)
            rc = proc.wait()  # ended: its exit code
            note(f"simulator exited with code {rc}")
        finally:
            for b in buses:
                b.shutdown()
        try:
            report = load_report(sim_out)
        except RunFolderError as e:
            # A simulator that died writes no report (or, before hilsim wrote
            # its files whole, half of one): the run is judged without it.
            report = None
            note(f"no simulator report to judge the run by: {e}")
        raw = [(m.arbitration_id, bytes(m.data)) for m in recorder.frames]
        result = RunResult(self.s, decode_recording(self.codec, raw, recorder.ticks), report, rc, log,
                           ecu.watchdog_trips_s, timed_out=watch.killed, frames=recorder.frames)
        result.outcomes = judge(result, self.with_ecu, self.emulated)
        return result

    def _drive(self, watch: Deadline, ticks: TickClock | None, bench: Bench, recorder: Recorder, ecu: EcuNode,
               sent: SentFrames | None, note: Callable[[str], None]) -> None:
        """The bench, the recorder and the ECU until the simulator ends (or is killed)."""

        def ended() -> bool:
            if not watch.ended():
                return False
            if watch.killed:
                note(f"simulator killed: the run took longer than {self.timeout_s:g} s wall")
            return True

        def settle(now: float) -> None:
            if sent is not None and (missed := sent.wait(recorder.bus, recorder.keep, SENT_FRAMES_TIMEOUT_S)):
                note(f"{missed} frames of the bench and ECU not back on the bus within {SENT_FRAMES_TIMEOUT_S:g} s")

        cpu0, wall0 = time.process_time(), time.monotonic()
        if ticks is not None:
            # Per tick: what the tick brought, then the bench's and the ECU's answers to it,
            # each on the bus before what comes next reads it.
            try:
                answered = run_on_ticks([recorder.step, bench.step, settle] + ([ecu.step, settle] if self.with_ecu else []),
                                        ticks, ended)
            finally:
                ticks.close()
            note(f"bench and ECU: {time.process_time() - cpu0:.1f} s CPU in {time.monotonic() - wall0:.1f} s "
                 f"wall, {answered} ticks answered")
            watch.proc.wait()
            return
        tasks = [bench.step, recorder.step] + ([ecu.step] if self.with_ecu else [])
        # The bench and the ECU share the period; both scale with the real-time factor.
        late = run_periodic(tasks, BENCH_PERIOD_S / self.factor, ended)
        note(f"bench and ECU: {time.process_time() - cpu0:.1f} s CPU in {time.monotonic() - wall0:.1f} s "
             f"wall, {late} periods late")
        # The ECU sees the simulator's end as its frames stopping.
        end = time.monotonic() + 2 * ecu.cal.watchdog_s / self.factor
        if self.with_ecu:
            run_periodic([ecu.step], ecu.cal.period_s / self.factor, lambda: time.monotonic() > end)
