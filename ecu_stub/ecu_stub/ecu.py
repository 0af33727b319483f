"""The emulated ECU on the bus: reads the engine frames and the bench's
pedal, runs its control task on a drift-free period (or, in lock-step, on
each HIL_Tick the simulator sends), sends its three command frames, and
watches the engine frames (none for `watchdog_ms` of simulated time: safe
state, logged; they come back: running again, logged)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import can
import cantools

from .control import Calibration, Commands, Ecu, EngineData
from .frames import FrameCodec

SIMULATOR_NODE = "HILSIM"
TICK_FRAME = "HIL_Tick"  # last in each CAN tick; in lock-step the simulator waits for its answer


def is_data_frame(msg: can.Message) -> bool:
    return not (msg.is_error_frame or msg.is_remote_frame)


@dataclass
class BusView:
    """The latest value of every signal seen on the bus, checked."""

    codec: FrameCodec
    values: dict[str, float] = field(default_factory=dict)
    frames: dict[str, int] = field(default_factory=dict)
    bad_checksum: int = 0
    unknown: int = 0
    last_engine_frame: float | None = None  # monotonic time

    def take(self, frame_id: int, data: bytes, now: float) -> str | None:
        """Decodes one data frame; returns its name, or None if it is not usable."""
        try:
            d = self.codec.decode(frame_id, data)
        except (KeyError, cantools.database.errors.Error):  # not in the DBC, or the wrong length
            self.unknown += 1
            return None
        if not d.checksum_ok:
            self.bad_checksum += 1
            return None
        self.values.update(d.values)
        self.frames[d.name] = self.frames.get(d.name, 0) + 1
        if self.codec.db.get_message_by_name(d.name).senders == [SIMULATOR_NODE]:
            self.last_engine_frame = now
        return d.name

    def drain(self, bus: can.BusABC) -> list[str]:
        """Takes every queued frame; returns the names of those it used, in order."""
        names = []
        while (msg := bus.recv(timeout=0)) is not None:
            if is_data_frame(msg) and (name := self.take(msg.arbitration_id, bytes(msg.data), time.monotonic())):
                names.append(name)
        return names


class EcuNode:
    """One ECU on one bus. `step()` is its periodic task."""

    READS = ("ENG_Speed", "ENG_Intake", "ENG_Lambda", "ENG_Exhaust", "BENCH_Pedal")
    NEEDS = ("EngineSpeed", "MAP", "BoostPressure", "MAF", "Lambda", "IntakeAirTemp")

    def __init__(self, bus: can.BusABC, codec: FrameCodec, calibration: Calibration, realtime_factor: float,
                 log: Callable[[str], None], lockstep: bool = False, warm_engine: bool = False) -> None:
        self.bus, self.codec, self.cal = bus, codec, calibration
        # Only the frames it reads reach it (kernel filters): less to decode.
        bus.set_filters([{"can_id": codec.db.get_message_by_name(n).frame_id, "can_mask": 0x7FF, "extended": False}
                         for n in self.READS])
        self.factor = realtime_factor
        # In lock-step the watchdog counts simulated time (the ticks), not wall time.
        self.lockstep = lockstep
        self.last_engine_sim_s = 0.0
        self.log = log
        self.view = BusView(codec)
        self.ecu = Ecu(calibration, warm_engine=warm_engine)
        self.state = "waiting"  # waiting (no engine yet) -> running <-> safe
        self.watchdog_trips_s: list[float] = []  # simulated time of each trip, by `sim_clock`
        self.sim_clock: Callable[[], float] = lambda: 0.0
        self.counter = 0
        self.last_commands: Commands | None = None

    def sim_time_silent(self, now: float) -> float:
        assert self.view.last_engine_frame is not None
        if self.lockstep:
            return self.sim_clock() - self.last_engine_sim_s
        return (now - self.view.last_engine_frame) * self.factor

    def step(self, now: float) -> None:
        seen = self.view.drain(self.bus)
        if any(self.codec.db.get_message_by_name(n).senders == [SIMULATOR_NODE] for n in seen):
            self.last_engine_sim_s = self.sim_clock()
        if self.view.last_engine_frame is None or any(n not in self.view.values for n in self.NEEDS):
            return  # nothing to control yet; the simulator holds its configured inputs
        if self.state == "waiting":
            self.state = "running"
            self.log("engine frames seen: running")
        silent = self.sim_time_silent(now)
        if silent > self.cal.watchdog_s:
            if self.state != "safe":
                self.state = "safe"
                self.watchdog_trips_s.append(self.sim_clock())
                self.log(f"watchdog: no engine frame for {silent * 1e3:.0f} ms (limit "
                         f"{self.cal.watchdog_s * 1e3:.0f} ms): safe state")
            commands = self.ecu.safe_commands()
        else:
            if self.state == "safe":
                self.state = "running"
                self.log("engine frames back: running")
            v = self.view.values
            engine = EngineData(*(v[n] for n in self.NEEDS))
            commands = self.ecu.step(engine, v.get("PedalPos", 0.0), self.cal.period_s)
        self.send(commands)

    def send(self, c: Commands) -> None:
        frames = {
            "ECU_Airpath": {"ThrottleCmd": c.throttle_pct, "WastegateCmd": c.wastegate_pct,
                            "CamIntakeCmd": c.cam_intake_deg, "CamExhaustCmd": c.cam_exhaust_deg},
            "ECU_Ignition": {f"SparkAdvCyl{i + 1}": s for i, s in enumerate(c.spark_deg)},
            "ECU_Fuel": {f"FuelMassCyl{i + 1}": f for i, f in enumerate(c.fuel_mg)},
        }
        for name, values in frames.items():
            message = self.codec.db.get_message_by_name(name)
            clamped = {s.name: min(max(values[s.name], s.minimum), s.maximum)
                       for s in message.signals if s.name in values}
            self.bus.send(can.Message(arbitration_id=message.frame_id, is_extended_id=False,
                                      data=self.codec.encode(name, clamped, self.counter)))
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
    """Lock-step: waits for each HIL_Tick on its own socket and knows its simulated time. The
    kernel delivers a frame to every socket before the next frame is sent, so when the tick is
    here, the tick's other frames are in every other socket's queue too."""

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
