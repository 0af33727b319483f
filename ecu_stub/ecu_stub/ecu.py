"""The emulated ECU on the bus: reads the engine frames and the bench's
pedal, runs its control task on a drift-free period (or, in lock-step, on
each HIL_Tick the simulator sends), sends its three command frames and its
diagnostics frame, and watches the engine frames (none for `watchdog_ms` of
simulated time: safe state, logged; they come back: running again, logged;
a DTC set: logged with its fallback)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import can

from .control import Calibration, Commands, Ecu, EngineData
from .diagnostics import DIAG_FRAME, BusChecks, Diagnostics
from .frames import Decoded, FrameCodec

SIMULATOR_NODE = "HILSIM"
TICK_FRAME = "HIL_Tick"  # last in each CAN tick; in lock-step the simulator waits for its answer


def is_data_frame(msg: can.Message) -> bool:
    return not (msg.is_error_frame or msg.is_remote_frame)


@dataclass
class BusView:
    """The latest value of every signal seen on the bus, checked."""

    codec: FrameCodec
    values: dict[str, float] = field(default_factory=dict)
    frames: dict[str, int] = field(default_factory=dict)     # valid frames per frame name
    faults: dict[str, int] = field(default_factory=dict)     # wrong length, bad checksum or counter not +1
    counters: dict[str, int] = field(default_factory=dict)   # the last valid frame's, none after a fault
    last_seen: dict[str, float] = field(default_factory=dict)  # monotonic time of each frame's last valid one
    unknown: int = 0

    def take(self, frame_id: int, data: bytes, now: float) -> Decoded | None:
        """Decodes one data frame; returns it, or None if it is not usable (its values are not taken)."""
        try:
            message = self.codec.db.get_message_by_frame_id(frame_id)
        except KeyError:
            self.unknown += 1
            return None
        if len(data) != message.length:
            self.fault(message.name)
            return None
        d = self.codec.decode(frame_id, data)
        if not d.checksum_ok:
            self.fault(d.name)
            return None
        last = self.counters.get(d.name)
        self.counters[d.name] = d.counter
        if last is not None and d.counter != (last + 1) & 0x0F:
            # Frames lost or repeated in between: counted; this one checks out and is used.
            self.faults[d.name] = self.faults.get(d.name, 0) + 1
        self.values.update(d.values)
        self.frames[d.name] = self.frames.get(d.name, 0) + 1
        self.last_seen[d.name] = now
        return d

    def fault(self, name: str) -> None:
        self.faults[name] = self.faults.get(name, 0) + 1
        # As the simulator does: any counter after a bad frame, so that one fault counts once.
        self.counters.pop(name, None)

    def drain(self, bus: can.BusABC) -> list[Decoded]:
        """Takes every queued frame; returns those it used, in order."""
        used = []
        while (msg := bus.recv(timeout=0)) is not None:
            if is_data_frame(msg) and (d := self.take(msg.arbitration_id, bytes(msg.data), time.monotonic())):
                used.append(d)
        return used


class EcuNode:
    """One ECU on one bus. `step()` is its periodic task."""

    READS = ("ENG_Speed", "ENG_Torque", "ENG_Intake", "ENG_Lambda", "ENG_Exhaust", "BENCH_Pedal")
    NEEDS = ("EngineSpeed", "MAP", "BoostPressure", "MAF", "Lambda", "IntakeAirTemp")

    def __init__(self, bus: can.BusABC, codec: FrameCodec, calibration: Calibration, realtime_factor: float,
                 log: Callable[[str], None], lockstep: bool = False, warm_engine: bool = False) -> None:
        self.bus, self.codec, self.cal = bus, codec, calibration
        # Only the frames it reads reach it (kernel filters): less to decode.
        bus.set_filters([{"can_id": codec.db.get_message_by_name(n).frame_id, "can_mask": 0x7FF, "extended": False}
                         for n in self.READS])
        self.engine_frames = [n for n in self.READS if codec.db.get_message_by_name(n).senders == [SIMULATOR_NODE]]
        self.factor = realtime_factor
        # In lock-step the watchdog counts simulated time (the ticks), not wall time.
        self.lockstep = lockstep
        self.seen_sim_s: dict[str, float] = {}  # lock-step: each engine frame's last valid one, by `sim_clock`
        self.log = log
        self.view = BusView(codec)
        self.ecu = Ecu(calibration, warm_engine=warm_engine)
        self.diagnostics = Diagnostics(calibration, {n: codec.db.get_message_by_name(n).cycle_time * 1e-3
                                                     for n in self.engine_frames})
        self.faults_seen = 0  # engine-frame faults passed to the diagnostics so far
        self.crank_angle: tuple[int, float] | None = None  # the latest ENG_Speed's counter and CrankAngle
        self.state = "waiting"  # waiting (no engine yet) -> running <-> safe
        self.watchdog_trips_s: list[float] = []  # simulated time of each trip, by `sim_clock`
        self.sim_clock: Callable[[], float] = lambda: 0.0
        self.counter = 0
        self.last_commands: Commands | None = None
        self.sent: SentFrames | None = None  # lock-step: every frame it sends goes through it

    def silent_s(self, frame: str, now: float) -> float:
        """Simulated time since the engine frame's last valid one."""
        if self.lockstep:
            return self.sim_clock() - self.seen_sim_s[frame]
        return (now - self.view.last_seen[frame]) * self.factor

    def crank_samples(self, seen: list[Decoded]) -> list[tuple[float, float]]:
        """(CrankAngle, TorqueBrakeInst) of each tick: ENG_Speed and ENG_Torque are sent at the same
        step, in that order, and their counters step together, so equal counters mean one tick."""
        samples = []
        for d in seen:
            if d.name == "ENG_Speed":
                self.crank_angle = (d.counter, d.values["CrankAngle"])
            elif d.name == "ENG_Torque" and self.crank_angle is not None and self.crank_angle[0] == d.counter:
                samples.append((self.crank_angle[1], d.values["TorqueBrakeInst"]))
                self.crank_angle = None
        return samples

    def step(self, now: float) -> None:
        seen = self.view.drain(self.bus)
        crank = self.crank_samples(seen)
        for d in seen:
            if d.name in self.engine_frames:
                self.seen_sim_s[d.name] = self.sim_clock()
        if not any(n in self.view.last_seen for n in self.engine_frames) or any(n not in self.view.values for n in self.NEEDS):
            return  # nothing to control yet; the simulator holds its configured inputs
        if self.state == "waiting":
            self.state = "running"
            self.log("engine frames seen: running")
            # A frame not seen yet is silent from here; the diagnostics' clock starts here.
            for n in self.engine_frames:
                self.view.last_seen.setdefault(n, now)
                self.seen_sim_s.setdefault(n, self.sim_clock())
            self.diagnostics.t_s = self.sim_clock()
        faults = sum(self.view.faults.get(n, 0) for n in self.engine_frames)
        bus = BusChecks({n: self.silent_s(n, now) for n in self.engine_frames}, faults - self.faults_seen, crank)
        self.faults_seen = faults
        silent = min(bus.silent_s.values())
        if silent > self.cal.watchdog_s:
            if self.state != "safe":
                self.state = "safe"
                self.watchdog_trips_s.append(self.sim_clock())
                self.log(f"watchdog: no engine frame for {silent * 1e3:.0f} ms (limit "
                         f"{self.cal.watchdog_s * 1e3:.0f} ms): safe state")
            new = self.diagnostics.step(None, self.ecu.internals, bus, self.cal.period_s)
            commands = self.ecu.safe_commands()
        else:
            if self.state == "safe":
                self.state = "running"
                self.log("engine frames back: running")
            v = self.view.values
            engine = EngineData(*(v[n] for n in self.NEEDS))
            # On this task's data and the control laws' internals of the last task; its fallbacks from now.
            new = self.diagnostics.step(engine, self.ecu.internals, bus, self.cal.period_s)
            commands = self.ecu.step(engine, v.get("PedalPos", 0.0), self.cal.period_s, self.diagnostics.fallbacks)
        for code in new:
            self.log(f"DTC {code} set at t = {self.diagnostics.t_s:.3f} s, fallback: {self.diagnostics.fallback_text(code)}")
        self.send(commands)

    def send(self, c: Commands) -> None:
        frames = {
            "ECU_Airpath": {"ThrottleCmd": c.throttle_pct, "WastegateCmd": c.wastegate_pct,
                            "CamIntakeCmd": c.cam_intake_deg, "CamExhaustCmd": c.cam_exhaust_deg},
            "ECU_Ignition": {f"SparkAdvCyl{i + 1}": s for i, s in enumerate(c.spark_deg)},
            "ECU_Fuel": {f"FuelMassCyl{i + 1}": f for i, f in enumerate(c.fuel_mg)},
            DIAG_FRAME: self.diagnostics.frame_values(),  # after the commands: the simulator does not wait for it
        }
        for name, values in frames.items():
            message = self.codec.db.get_message_by_name(name)
            clamped = {s.name: min(max(values[s.name], s.minimum), s.maximum)
                       for s in message.signals if s.name in values}
            send(self.bus, can.Message(arbitration_id=message.frame_id, is_extended_id=False,
                                       data=self.codec.encode(name, clamped, self.counter)), self.sent)
        self.counter = (self.counter + 1) & 0x0F
        self.last_commands = c


def raise_to_fifo(priority: int) -> str:
    """SCHED_FIFO for this process (where the simulator's workers share its
    CPUs, the ECU must not starve behind them); says what it got."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        return f"running at SCHED_FIFO {priority}"
    except PermissionError:
        return f"no permission for SCHED_FIFO {priority}: staying at SCHED_OTHER"


class TickClock:
    """Lock-step: waits for each HIL_Tick on its own socket and knows its simulated time. vcan
    hands a frame to every socket at once and delivers the frames one CPU sends in the order
    sent; the simulator sends a tick's frames from one CPU (in lock-step it pins its I/O thread),
    so when the tick is here, the tick's other frames are in every other socket's queue too."""

    def __init__(self, channel: str, codec: FrameCodec) -> None:
        self.message = codec.db.get_message_by_name(TICK_FRAME)
        self.bus = can.Bus(interface="socketcan", channel=channel,
                           can_filters=[{"can_id": self.message.frame_id, "can_mask": 0x7FF, "extended": False}])
        self.t_s = 0.0
        self.ticks = 0

    def wait(self, timeout_s: float) -> bool:
        """True at the next tick (its time in t_s), False after timeout_s without one."""
        msg = self.bus.recv(timeout=timeout_s)
        if msg is None or not is_data_frame(msg) or len(msg.data) != self.message.length:
            return False
        self.t_s = float(self.message.decode(bytes(msg.data))["SimTime"])
        self.ticks += 1
        return True

    def close(self) -> None:
        self.bus.shutdown()


class SentFrames:
    """Lock-step: the frames this process sent, until a socket of its own has them back. vcan
    hands a frame to every socket at once, but only when the CPU it was sent on gets to it: its
    backlog can wait behind a real-time thread (bench/results.md). The ECU reads the bench's
    frames of a tick, and the recorder the ECU's, only once they are there."""

    def __init__(self) -> None:
        self.pending: list[tuple[int, bytes]] = []

    def send(self, bus: can.BusABC, msg: can.Message) -> None:
        bus.send(msg)
        self.pending.append((msg.arbitration_id, bytes(msg.data)))

    def wait(self, bus: can.BusABC, take: Callable[[can.Message], None], timeout_s: float) -> int:
        """Reads `bus` (each frame to `take`) until every frame sent came back or timeout_s (wall)
        passed; returns how many did not, and forgets them."""
        deadline = time.monotonic() + timeout_s
        while self.pending and (left := deadline - time.monotonic()) > 0:
            msg = bus.recv(timeout=left)
            if msg is None:
                break
            take(msg)
            try:
                self.pending.remove((msg.arbitration_id, bytes(msg.data)))
            except ValueError:
                pass  # someone else's frame
        missed = len(self.pending)
        self.pending.clear()
        return missed


def send(bus: can.BusABC, msg: can.Message, sent: SentFrames | None) -> None:
    """Sends; in lock-step through `sent`, which then waits for it to come back."""
    if sent is None:
        bus.send(msg)
    else:
        sent.send(bus, msg)


def run_on_ticks(tasks: list[Callable[[float], None]], ticks: TickClock, done: Callable[[], bool]) -> int:
    """Lock-step: runs the tasks once per HIL_Tick, until `done()`. Returns the ticks answered."""
    while not done():
        if ticks.wait(0.1):
            now = time.monotonic()
            for task in tasks:
                task(now)
    return ticks.ticks


def run_periodic(tasks: list[Callable[[float], None]], period_s: float, done: Callable[[], bool]) -> int:
    """Runs the tasks every `period_s` (wall) on absolute deadlines, so the
    period never drifts; a late task runs at once and the schedule stays.
    Returns how many periods started late by more than one period."""
    start = time.monotonic()
    n, late = 0, 0
    while not done():
        now = time.monotonic()
        for task in tasks:
            task(now)
        n += 1
        wait = start + n * period_s - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        elif -wait > period_s:
            late += 1
    return late
