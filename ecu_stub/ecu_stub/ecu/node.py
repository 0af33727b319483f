"""The emulated ECU on the bus: reads the engine frames and the bench's
pedal, runs its control task on a drift-free period (or, in lock-step, on
each HIL_Tick the simulator sends), sends its three command frames and its
diagnostics frame, and watches the engine frames (none for `watchdog_ms` of
simulated time: safe state, logged; they come back: running again, logged;
a DTC set: logged with its fallback)."""

from __future__ import annotations

from collections.abc import Callable

import can

from ..bus.frames import Decoded, FrameCodec
from ..bus.lockstep import SentFrames, send
from ..bus.view import BusView
from .calibration import Calibration
from .control import Ecu
from .diagnostics import BusChecks, Diagnostics
from .dtcs import DIAG_FRAME
from .types import Commands, EngineData

SIMULATOR_NODE = "HILSIM"


class EcuNode:
    """One ECU on one bus. `step()` is its periodic task."""

    READS = ("ENG_Speed", "ENG_Torque", "ENG_Intake", "ENG_Lambda", "ENG_Exhaust", "BENCH_Pedal")
    NEEDS = ("EngineSpeed", "MAP", "BoostPressure", "MAF", "Lambda", "IntakeAirTemp")

    def __init__(self, bus: can.BusABC, codec: FrameCodec, calibration: Calibration, realtime_factor: float,
                 log: Callable[[str], None], lockstep: bool = False, warm_engine: bool = False,
                 sim_clock: Callable[[], float] = lambda: 0.0, sent: SentFrames | None = None) -> None:
        """`sim_clock`: the simulated time the bus tells (the watchdog's trips, lock-step's frame
        ages); `sent`: lock-step's record of the frames sent, each waited for back on the bus."""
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
        self.sim_clock = sim_clock
        self.counter = 0
        self.last_commands: Commands | None = None
        self.sent = sent  # lock-step: every frame it sends goes through it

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
