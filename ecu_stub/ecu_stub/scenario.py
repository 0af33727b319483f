"""Closed-loop scenarios: a YAML file schedules the bench (pedal, dynamometer
speed and load, sent as the DBC's BENCH frames) over simulated time and
states what must hold. The runner starts the simulator in real time on the
interface, runs the stub ECU beside it (or leaves the bus to another
controller), records the decoded bus traffic, and judges the assertions on
that traffic and on the simulator's report."""

from __future__ import annotations

import bisect
import difflib
import json
import math
import subprocess
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import can

from .control import Calibration
from .diagnostics import CODES, cylinders_text, signal_name
from .ecu import (TICK_FRAME, BusView, EcuNode, SentFrames, TickClock, is_data_frame, raise_to_fifo, run_on_ticks,
                  run_periodic, send)
from .frames import FrameCodec
from .run_folder import RunFolderError, load_report
from .yaml_file import ConfigError, Node, beside, load

BENCH_PERIOD_S = 0.010  # the BENCH frames' GenMsgCycleTime
# Lock-step: how long (wall) the recorder waits for the bench's and the ECU's frames to come back
# (milliseconds even under TCG). A frame that never does never reached the simulator either, which
# ends the run at its own can.lockstep_timeout_s; the ECU log says how many.
SENT_FRAMES_TIMEOUT_S = 10.0


@dataclass(frozen=True)
class Profile:
    """Value over simulated time through (t, value) points, linear between
    them; two points at one time make a step."""

    t: tuple[float, ...]
    v: tuple[float, ...]

    def __call__(self, t_s: float) -> float:
        i = bisect.bisect_right(self.t, t_s)
        if i == 0:
            return self.v[0]
        if i == len(self.t):
            return self.v[-1]
        t0, t1, v0, v1 = self.t[i - 1], self.t[i], self.v[i - 1], self.v[i]
        return v1 if t1 == t0 else v0 + (v1 - v0) * (t_s - t0) / (t1 - t0)


def _profile(node: Node, key: str) -> Profile:
    points = node.get(key)
    if (not isinstance(points, list) or not points
            or not all(isinstance(p, list) and len(p) == 2 and all(isinstance(x, (int, float)) for x in p) for p in points)):
        raise node.fail(key, "expected a list of [time_s, value] points")
    t = tuple(float(p[0]) for p in points)
    if any(b < a for a, b in zip(t, t[1:])):
        raise node.fail(key, "the times must not decrease")
    return Profile(t, tuple(float(p[1]) for p in points))


@dataclass(frozen=True)
class Assertion:
    name: str
    kind: str                    # within, reaches, overruns_below, no_failsafe, dtc, dtc_not_set
    signal: str = ""
    low: float = 0.0
    high: float = 0.0
    from_s: float = 0.0
    to_s: float = 0.0
    value: float = 0.0
    max_fraction: float = 0.0
    codes: tuple[str, ...] = ()  # dtc (one), dtc_not_set


KINDS = ("within", "reaches", "overruns_below", "no_failsafe", "dtc", "dtc_not_set")


def _no_such(what: str, name: object, choices: list[str], where: str = "") -> str:
    close = difflib.get_close_matches(str(name), choices, n=1)
    return f"no {what} '{name}'{where}" + (f"; did you mean '{close[0]}'?" if close else "")


def _code(n: Node, key: str, name: object) -> str:
    if name not in CODES:
        raise n.fail(key, _no_such("DTC", name, list(CODES)) + f" (the codes: {', '.join(CODES)})")
    return str(name)


def _window(n: Node) -> tuple[float, float]:
    window = (n.number("from_s", lo=0), n.number("to_s", lo=0))
    if window[1] <= window[0]:
        raise n.fail("to_s", "must be after from_s")
    return window


def _assertion(n: Node, signals: set[str]) -> Assertion:
    name = n.string("name")
    kinds = [k for k in KINDS if k in n.values]
    if len(kinds) != 1:
        raise n.fail(None, f"expected exactly one of: {', '.join(KINDS)}")
    kind = kinds[0]
    if kind in ("within", "reaches"):
        n.check_keys({"name", kind, "signal", "from_s", "to_s"})
        signal = n.string("signal")
        if signal not in signals:
            raise n.fail("signal", _no_such("signal", signal, sorted(signals), " in the DBC's frames"))
        window = _window(n)
        if kind == "within":
            band = n.get("within")
            if not (isinstance(band, list) and len(band) == 2 and all(isinstance(x, (int, float)) for x in band)
                    and band[0] <= band[1]):
                raise n.fail("within", "expected [low, high] with low <= high (equal: an exact value)")
            return Assertion(name, kind, signal, float(band[0]), float(band[1]), *window)
        return Assertion(name, kind, signal, from_s=window[0], to_s=window[1], value=n.number("reaches"))
    if kind == "overruns_below":
        n.check_keys({"name", kind})
        return Assertion(name, kind, max_fraction=n.number("overruns_below", lo=0, hi=1))
    if kind == "dtc":
        n.check_keys({"name", kind, "from_s", "set_within_s"})
        code = _code(n, "dtc", n.get("dtc"))
        from_s = n.number("from_s", lo=0)
        return Assertion(name, kind, codes=(code,), from_s=from_s, to_s=from_s + n.number("set_within_s", lo=0))
    if kind == "dtc_not_set":
        n.check_keys({"name", kind, "from_s", "to_s"})
        which = n.get("dtc_not_set")
        if which == "any":
            codes = CODES
        elif isinstance(which, list) and which:
            codes = tuple(_code(n, "dtc_not_set", c) for c in which)
        else:
            raise n.fail("dtc_not_set", f"expected any or a list of DTCs, got {which!r}")
        window = _window(n)
        return Assertion(name, kind, codes=codes, from_s=window[0], to_s=window[1])
    n.check_keys({"name", kind})
    if n.get("no_failsafe") is not True:
        raise n.fail("no_failsafe", "expected true")
    return Assertion(name, kind)


@dataclass(frozen=True)
class Scenario:
    file: Path
    name: str
    simulator_config: Path
    calibration: Path
    duration_s: float
    pedal: Profile
    speed: Profile
    load_torque: Profile
    assertions: list[Assertion]
    initial_state: Path | None = None  # a saved, settled engine (`hilsim run --save-state`)
    has_faults: bool = False  # a `faults:` list, which the simulator reads and checks (can.faults_file)

    @staticmethod
    def load(path: str | Path, codec: FrameCodec) -> Scenario:
        n = load(path)
        n.check_keys({"name", "simulator", "ecu", "initial_state", "duration_s", "profiles", "faults", "assertions"})
        prof = n.section("profiles")
        prof.check_keys({"pedal_pct", "speed_rpm", "load_Nm"})
        # Any signal on the bus: the engine's, and the ECU's own commands and codes (its reaction).
        bus_signals = {s for m in codec.db.messages for s in codec.payload_signals(m.name)}
        items = n.get("assertions")
        if not isinstance(items, list) or not all(isinstance(a, Node) for a in items):
            raise n.fail("assertions", "expected a list of assertions (maps)")
        simulator = beside(n.file, n.string("simulator"))
        if not simulator.exists():
            raise n.fail("simulator", f"no simulator config '{simulator}'")
        calibration = beside(n.file, n.string("ecu"))
        if not calibration.is_file():
            raise n.fail("ecu", f"no ECU calibration '{calibration}'")
        state = beside(n.file, n.string("initial_state")) if n.get("initial_state", None) is not None else None
        if state is not None and not state.exists():
            raise n.fail("initial_state", f"no state file '{state}' (tools/make_states.sh writes the shipped ones)")
        return Scenario(Path(path), n.string("name"), simulator, calibration,
                        n.number("duration_s", lo=0.01, hi=1e5), _profile(prof, "pedal_pct"),
                        _profile(prof, "speed_rpm"), _profile(prof, "load_Nm"),
                        [_assertion(a, bus_signals) for a in items], state, n.get("faults", None) is not None)


@dataclass
class Recording:
    """Rows of the decoded bus at each bench tick (simulated time), plus the ECU's internals."""

    columns: list[str] = field(default_factory=list)
    rows: list[list[float]] = field(default_factory=list)

    def column(self, name: str) -> list[float]:
        i = self.columns.index(name)
        return [r[i] for r in self.rows]

    def write_csv(self, path: Path, units: dict[str, str]) -> None:
        with path.open("w") as f:
            f.write(",".join(f"{c} [{units.get(c, '')}]" for c in self.columns) + "\n")
            for r in self.rows:
                f.write(",".join(f"{x:.9g}" for x in r) + "\n")


# The stub ECU's variables recorded beside the bus, with their units.
INTERNALS = {"ecu.boost_target": "kPa", "ecu.air": "mg", "ecu.fuel_desired": "mg", "ecu.lambda_trim": "1",
             "ecu.film": "mg", "ecu.safe_state": "1", "ecu.map_model": "kPa"}


def internal_values(ecu: EcuNode) -> list[float]:
    """The ECU's INTERNALS now, in that order."""
    i, model = ecu.ecu.internals, ecu.diagnostics.map_model_kPa
    return [i.boost_target_kPa, i.air_mg, i.fuel_desired_mg, i.lambda_trim, i.film_mg, float(ecu.state == "safe"),
            model if model is not None else float("nan")]


def decode_recording(codec: FrameCodec, raw: list[tuple[int, bytes]], ticks: list[tuple[float, int, list[float]]]) -> Recording:
    """One row per bench tick: the latest decoded value of every signal, then the ECU's internals."""
    view = BusView(codec)
    signals = [n for m in codec.db.messages for n in codec.payload_signals(m.name)]
    rec = Recording(["t", *signals, *INTERNALS])
    done = 0
    for t, upto, internals in ticks:
        for frame_id, data in raw[done:upto]:
            view.take(frame_id, data, 0.0)
        done = upto
        rec.rows.append([t, *(view.values.get(c, float("nan")) for c in signals), *internals])
    return rec


class SimClock:
    """Simulated time as the engine frames tell it, not the wall clock: the
    frames are phase-locked to the simulator's steps, so the n-th ENG_Speed
    frame is at (n - 1) cycles, and each ENG_Status frame gives the time
    itself. A simulator that falls behind real time slows this clock too."""

    def __init__(self, codec: FrameCodec, cycle_s: float = 0.010) -> None:
        self.speed_id = codec.db.get_message_by_name("ENG_Speed").frame_id
        self.status = codec.db.get_message_by_name("ENG_Status")
        self.tick = codec.db.get_message_by_name(TICK_FRAME)
        self.cycle_s = cycle_s
        self.t_s = 0.0
        self._status_t: float | None = None
        self._speed_frames = 0
        self._speed_frames_at_status = 0

    @property
    def started(self) -> bool:
        return self._speed_frames > 0

    def raw_frame(self, frame_id: int, data: bytes) -> None:
        if frame_id == self.tick.frame_id and len(data) == self.tick.length:
            # Each tick says its time (a simulator bound without it is counted by ENG_Speed below).
            self.t_s = float(self.tick.decode(data)["SimTime"])
            return
        if frame_id == self.speed_id:
            self._speed_frames += 1
        elif frame_id == self.status.frame_id and len(data) == self.status.length:
            # Sent at the same step as an ENG_Speed frame, after it.
            self._status_t = float(self.status.decode(data)["SimTime"])
            self._speed_frames_at_status = self._speed_frames
        else:
            return
        if self._status_t is None:
            self.t_s = (self._speed_frames - 1) * self.cycle_s
        else:
            self.t_s = self._status_t + (self._speed_frames - self._speed_frames_at_status) * self.cycle_s


@dataclass
class Outcome:
    name: str
    passed: bool
    detail: str
    judged: bool = True  # False: reported only (timing under an emulator)
    # The figure that decided it, in the signal's unit: the value nearest its band's edge (within),
    # the highest in the window (reaches), the overrun fraction, the seconds until a DTC set, the
    # number of codes set or frames at fail-safe, the steps completed; NaN where there was none.
    value: float = math.nan


@dataclass
class RunResult:
    scenario: Scenario
    recording: Recording
    report: dict | None
    simulator_rc: int
    ecu_log: list[str]
    watchdog_trips_s: list[float]  # simulated time of each trip
    outcomes: list[Outcome] = field(default_factory=list)
    timed_out: bool = False  # the simulator was killed at the runner's timeout_s
    frames: list[can.Message] = field(default_factory=list)  # the bus as the recorder received it

    @property
    def passed(self) -> bool:
        return all(o.passed or not o.judged for o in self.outcomes)


class Deadline:
    """A process given `timeout_s` of wall time (0: no limit): killed once past it."""

    def __init__(self, proc: subprocess.Popen, timeout_s: float) -> None:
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


class Runner:
    def __init__(self, scenario: Scenario, codec: FrameCodec, out_dir: Path, *, channel: str, realtime_factor: float,
                 hilsim: Path, with_ecu: bool = True, simulator_settings: tuple[str, ...] = (),
                 priority: int = 0, emulated: bool = False, lockstep: bool = False, timeout_s: float = 0.0) -> None:
        self.s, self.codec, self.out = scenario, codec, out_dir
        self.channel, self.factor, self.hilsim, self.with_ecu = channel, realtime_factor, hilsim, with_ecu
        self.settings = simulator_settings
        self.priority = priority
        self.emulated = emulated
        self.lockstep = lockstep
        self.timeout_s = timeout_s  # wall seconds before the simulator is killed (0: no limit)

    def simulator_settings(self) -> list[str]:
        """The scenario's own, then the user's `--sim-set` (the last of one key wins)."""
        own = [f"run.initial_state={self.s.initial_state.resolve()}"] if self.s.initial_state else []
        if self.s.has_faults:
            own.append(f"can.faults_file={self.s.file.resolve()}")
        return [*own, *self.settings]

    def check_simulator(self) -> None:
        """The simulator reads its config, the scenario's faults included, and says what is wrong
        (file, line, key) before any bus is opened: raises ConfigError with its words."""
        r = subprocess.run([str(self.hilsim), "run", str(self.s.simulator_config), "--check",
                            *(a for kv in self.simulator_settings() for a in ("--set", kv))],
                           capture_output=True, text=True, timeout=120)
        if r.returncode != 0:
            raise ConfigError((r.stderr or r.stdout).strip().removeprefix("hilsim: configuration error: "))

    def check(self) -> Calibration:
        """What the run reads, checked before any folder or bus: the ECU calibration (returned) and
        the simulator's config with the scenario's faults and settings."""
        calibration = Calibration.load(self.s.calibration)
        self.check_simulator()
        return calibration

    def run(self) -> RunResult:
        calibration = self.check()
        self.out.mkdir(parents=True, exist_ok=True)
        log: list[str] = []
        clock = SimClock(self.codec)

        def note(line: str) -> None:
            log.append(f"t = {clock.t_s:8.3f} s  {line}")

        buses = [can.Bus(interface="socketcan", channel=self.channel) for _ in range(3)]
        bench_bus, record_bus, ecu_bus = buses
        try:
            ecu = EcuNode(ecu_bus, self.codec, calibration, self.factor, note,
                          lockstep=self.lockstep, warm_engine=self.s.initial_state is not None)
            ecu.sim_clock = lambda: clock.t_s
            sent = SentFrames() if self.lockstep else None  # what the bench and the ECU sent in this tick
            ecu.sent = sent
            frames: list[can.Message] = []  # every data frame as received: the bus files and the recording
            ticks: list[tuple[float, int, list[float]]] = []
            bench_counter = [0]
            sim_out = self.out / "sim"
            sim_out.mkdir(exist_ok=True)
            # hilsim clears an earlier run's files only once it is set up: the run is judged on its own.
            (sim_out / "report.json").unlink(missing_ok=True)
            with (sim_out / "stdout.txt").open("w") as stdout:
                tick_clock = TickClock(self.channel, self.codec) if self.lockstep else None
                pace = ["--mode", "lockstep"] if self.lockstep else ["--realtime-factor", repr(self.factor)]
                proc = subprocess.Popen(
                    [str(self.hilsim), "run", str(self.s.simulator_config), "--duration", repr(self.s.duration_s),
                     *pace, "--can-interface", self.channel, "--out", str(sim_out),
                     *(a for kv in self.simulator_settings() for a in ("--set", kv))],
                    stdout=stdout, stderr=subprocess.STDOUT)
                note(f"simulator started: {self.s.simulator_config}")
                watch = Deadline(proc, self.timeout_s)

                def ended() -> bool:
                    if not watch.ended():
                        return False
                    if watch.killed:
                        note(f"simulator killed: the run took longer than {self.timeout_s:g} s wall")
                    return True
                if self.priority:
                    note(raise_to_fifo(self.priority))  # after the launch: the simulator must not inherit it

                def bench(now: float) -> None:
                    t = clock.t_s
                    for name, values in (("BENCH_Dyno", {"SpeedSetpoint": self.s.speed(t), "LoadTorque": self.s.load_torque(t)}),
                                         ("BENCH_Pedal", {"PedalPos": self.s.pedal(t)})):
                        m = self.codec.db.get_message_by_name(name)
                        send(bench_bus, can.Message(arbitration_id=m.frame_id, is_extended_id=False,
                                                    data=self.codec.encode(name, values, bench_counter[0])), sent)
                    bench_counter[0] = (bench_counter[0] + 1) & 0x0F

                def keep(msg: can.Message) -> None:
                    # Raw frames only while running; decoded after the run.
                    if is_data_frame(msg):
                        frames.append(msg)
                        clock.raw_frame(msg.arbitration_id, bytes(msg.data))

                def record(now: float) -> None:
                    while (msg := record_bus.recv(timeout=0)) is not None:
                        keep(msg)
                    if clock.started:
                        ticks.append((clock.t_s, len(frames), internal_values(ecu)))

                def settle(now: float) -> None:
                    if sent is not None and (missed := sent.wait(record_bus, keep, SENT_FRAMES_TIMEOUT_S)):
                        note(f"{missed} frames of the bench and ECU not back on the bus within "
                             f"{SENT_FRAMES_TIMEOUT_S:g} s")

                cpu0, wall0 = time.process_time(), time.monotonic()
                if tick_clock is not None:
                    # Per tick: what the tick brought, then the bench's and the ECU's answers to it,
                    # each on the bus before what comes next reads it.
                    try:
                        answered = run_on_ticks([record, bench, settle] + ([ecu.step, settle] if self.with_ecu else []),
                                                tick_clock, ended)
                    finally:
                        tick_clock.close()
                    note(f"bench and ECU: {time.process_time() - cpu0:.1f} s CPU in {time.monotonic() - wall0:.1f} s "
                         f"wall, {answered} ticks answered")
                    proc.wait()
                else:
                    tasks = [bench, record] + ([ecu.step] if self.with_ecu else [])
                    # The bench and the ECU share the period; both scale with the real-time factor.
                    late = run_periodic(tasks, BENCH_PERIOD_S / self.factor, ended)
                    note(f"bench and ECU: {time.process_time() - cpu0:.1f} s CPU in {time.monotonic() - wall0:.1f} s "
                         f"wall, {late} periods late")
                    # The ECU sees the simulator's end as its frames stopping.
                    end = time.monotonic() + 2 * ecu.cal.watchdog_s / self.factor
                    if self.with_ecu:
                        run_periodic([ecu.step], ecu.cal.period_s / self.factor, lambda: time.monotonic() > end)
            rc = proc.returncode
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
        raw = [(m.arbitration_id, bytes(m.data)) for m in frames]
        result = RunResult(self.s, decode_recording(self.codec, raw, ticks), report, rc, log, ecu.watchdog_trips_s,
                           timed_out=watch.killed, frames=frames)
        result.outcomes = judge(result, self.with_ecu, self.emulated)
        return result


def judge(r: RunResult, with_ecu: bool, emulated: bool = False) -> list[Outcome]:
    """Every assertion, plus the run itself: the simulator must complete and
    (with the stub) the ECU's watchdog must never trip while it runs. Under
    a guest (tools/vcan_guest.sh) deadline figures say nothing about the
    machine, so they are reported, not judged."""
    out: list[Outcome] = []
    rep = r.report
    ended = rep["end"] if rep else "no report"
    sim_ok = r.simulator_rc == 0 and rep is not None and rep["end"] == "completed"
    out.append(Outcome("simulator run", sim_ok,
                       f"completed {rep['steps_done']} steps" if sim_ok else
                       f"simulator ended early: exit code {r.simulator_rc}, {ended}"
                       + (f" ({rep['end_reason']})" if rep and rep.get("end_reason") else "")
                       + (f" at t = {rep['sim_time_s']:.3f} s" if rep else ""),
                       value=float(rep["steps_done"]) if rep else math.nan))
    if with_ecu:
        # The trip when a completed simulator's frames stop at its end is
        # the plan; any other trip means the engine frames went missing.
        t_end = r.recording.rows[-1][0] if r.recording.rows else 0.0
        early = [t for t in r.watchdog_trips_s if not (sim_ok and t >= t_end - 0.02)]
        out.append(Outcome("ECU watchdog", not early, "never tripped during the run" if not early else
                           f"tripped at t = {early[0]:.3f} s: no engine frames, safe state", value=len(early)))
    t = r.recording.column("t") if r.recording.rows else []
    for a in r.scenario.assertions:
        o = _judge_one(a, r, t)
        if emulated and a.kind == "overruns_below":
            o.judged = False
            o.detail += "; not judged: a guest machine (--emulated), timing says nothing about real time"
        out.append(o)
    return out


def _judge_one(a: Assertion, r: RunResult, t: list[float]) -> Outcome:
    rep = r.report
    if a.kind == "overruns_below":
        if not rep:
            return Outcome(a.name, False, "no simulator report")
        overruns = sum(w["overruns"] for w in rep["workers"])
        steps = max(rep["steps_done"], 1) * len(rep["workers"])
        fraction = overruns / steps
        return Outcome(a.name, fraction <= a.max_fraction,
                       f"{overruns} overruns in {steps} worker steps ({fraction:.2%}, limit {a.max_fraction:.2%})",
                       value=fraction)
    if a.kind == "no_failsafe":
        if not rep or "can" not in rep:
            return Outcome(a.name, False, "no CAN section in the simulator report")
        bad = [f"{rx['frame']} {rx['first_fault']} at t = {rx['first_failsafe_s']:.3f} s"
               for rx in rep["can"]["receive"] if rx["failsafe_entries"] > 0]
        return Outcome(a.name, not bad, "no command went to its fail-safe" if not bad
                       else "fail-safe engaged: " + "; ".join(bad), value=len(bad))
    if a.kind in ("dtc", "dtc_not_set"):
        return _judge_dtc(a, r, t)
    if a.signal not in r.recording.columns:
        return Outcome(a.name, False, f"no {a.signal} on the bus (no engine frames recorded)")
    values = r.recording.column(a.signal)
    window = [(ti, v) for ti, v in zip(t, values) if a.from_s <= ti <= a.to_s]
    if not window:
        return Outcome(a.name, False, f"no samples between {a.from_s} s and {a.to_s} s (the run ended at "
                       f"{t[-1] if t else 0:.3f} s)")
    if a.kind == "within":
        # Nearest the band's edge (or farthest outside it), whichever edge that is.
        worst = max(window, key=lambda p: max(a.low - p[1], p[1] - a.high))
        outside = [(ti, v) for ti, v in window if not a.low <= v <= a.high]
        if not outside:
            return Outcome(a.name, True, f"{a.signal} in [{a.low:g}, {a.high:g}] from {a.from_s:g} to {a.to_s:g} s "
                                         f"(min {min(v for _, v in window):.4g}, max {max(v for _, v in window):.4g})",
                           value=worst[1])
        return Outcome(a.name, False, f"{a.signal} left [{a.low:g}, {a.high:g}] at t = {outside[0][0]:.3f} s "
                                      f"({outside[0][1]:.4g}); worst {worst[1]:.4g} at {worst[0]:.3f} s", value=worst[1])
    best = max(window, key=lambda p: p[1])
    reached = next(((ti, v) for ti, v in window if v >= a.value), None)
    if reached:
        return Outcome(a.name, True, f"{a.signal} reached {a.value:g} at t = {reached[0]:.3f} s "
                                     f"(by {a.to_s:g} s)", value=best[1])
    return Outcome(a.name, False, f"{a.signal} did not reach {a.value:g} by {a.to_s:g} s (highest {best[1]:.4g} "
                                  f"at {best[0]:.3f} s)", value=best[1])


def _judge_dtc(a: Assertion, r: RunResult, t: list[float]) -> Outcome:
    """On ECU_Diag as recorded: a code is set from the first row with its bit (latched). Rows after
    the first at the run's last time were recorded after the engine frames stopped (a paced ECU runs
    on its clock a while after the simulator's end): what the ECU saw then is the end, not a fault."""
    rec = r.recording
    if t:
        t = t[:t.index(t[-1]) + 1]
    seen = [ti for ti, v in zip(t, rec.column("DtcCount")) if not math.isnan(v)] if rec.rows else []
    if not seen:
        return Outcome(a.name, False, "no ECU_Diag frame recorded (the stub ECU, or a controller that sends it)")

    def set_at(code: str) -> tuple[float, float] | None:
        """(time, MisfireCylinders) of the first row with the code's bit."""
        return next(((ti, m) for ti, v, m in zip(t, rec.column(signal_name(code)), rec.column("MisfireCylinders"))
                     if v >= 0.5), None)

    def said(code: str, at: tuple[float, float]) -> str:
        cyl = f" (cylinders {cylinders_text(int(at[1]))})" if code == "MISFIRE" else ""
        return f"{code} set at t = {at[0]:.3f} s{cyl}"

    if a.kind == "dtc":
        code, within = a.codes[0], a.to_s - a.from_s
        at = set_at(code)
        if at is None:
            return Outcome(a.name, False, f"{code} not set (ECU_Diag recorded to t = {seen[-1]:.3f} s)")
        if at[0] < a.from_s:
            return Outcome(a.name, False, f"{said(code, at)}, before {a.from_s:g} s")
        return Outcome(a.name, at[0] <= a.to_s, f"{said(code, at)}, {at[0] - a.from_s:.3f} s after {a.from_s:g} s "
                                                f"(limit {within:g} s)", value=at[0] - a.from_s)
    if not any(a.from_s <= ti <= a.to_s for ti in seen):
        return Outcome(a.name, False, f"no ECU_Diag frame recorded between {a.from_s:g} s and {a.to_s:g} s")
    found = sorted(((code, at) for code in a.codes if (at := set_at(code)) is not None and at[0] <= a.to_s),
                   key=lambda found: found[1][0])
    which = "any DTC" if a.codes == CODES else ", ".join(a.codes)
    if not found:
        return Outcome(a.name, True, f"not set from {a.from_s:g} to {a.to_s:g} s: {which}", value=0)
    return Outcome(a.name, False, "; ".join(said(code, at) for code, at in found), value=len(found))


def verdict_table(r: RunResult) -> str:
    width = max(len(o.name) for o in r.outcomes)
    lines = [f"Scenario: {r.scenario.name} ({r.scenario.file})"]
    lines += [f"  {'SKIP' if not o.judged else 'PASS' if o.passed else 'FAIL'}  {o.name:<{width}}  {o.detail}"
              for o in r.outcomes]
    judged = [o for o in r.outcomes if o.judged]
    n_fail = sum(not o.passed for o in judged)
    skipped = len(r.outcomes) - len(judged)
    lines.append(f"Verdict: {'PASS' if not n_fail else 'FAIL'} ({len(judged) - n_fail} of {len(judged)} passed"
                 + (f", {skipped} not judged)" if skipped else ")"))
    return "\n".join(lines)


def junit_suite(name: str, classname: str, outcomes: list[Outcome], error: str = "") -> str:
    """One <testsuite>: a test case per outcome; `error` (a run that gave no verdict) as one erroring case."""
    failures = sum(o.judged and not o.passed for o in outcomes)
    skipped = sum(not o.judged for o in outcomes)
    cases = []
    for o in outcomes:
        body = (f"<skipped message={quoteattr(o.detail)}/>" if not o.judged else "" if o.passed
                else f"<failure message={quoteattr(o.detail)}>{escape(o.detail)}</failure>")
        cases.append(f'    <testcase classname={quoteattr(classname)} name={quoteattr(o.name)}>'
                     f"{body}<system-out>{escape(o.detail)}</system-out></testcase>")
    if error:
        cases.append(f'    <testcase classname={quoteattr(classname)} name="run">'
                     f"<error message={quoteattr(error.splitlines()[0] if error else '')}>{escape(error)}</error></testcase>")
    return (f'  <testsuite name={quoteattr(name)} tests="{len(cases)}" failures="{failures}" '
            f'errors="{int(bool(error))}" skipped="{skipped}">\n' + "\n".join(cases) + "\n  </testsuite>")


def write_junit_suites(suites: list[str], path: Path) -> None:
    path.write_text('<?xml version="1.0" encoding="UTF-8"?>\n<testsuites>\n' + "\n".join(suites) + "\n</testsuites>\n")


def write_junit(r: RunResult, path: Path) -> None:
    write_junit_suites([junit_suite(r.scenario.name, r.scenario.file.stem, r.outcomes)], path)


def write_verdict_json(r: RunResult, path: Path) -> None:
    """The verdict for programs (a campaign reads it): each outcome with its deciding value."""
    path.write_text(json.dumps({"scenario": r.scenario.name, "file": str(r.scenario.file), "passed": r.passed,
                                "outcomes": [asdict(o) for o in r.outcomes]}, indent=1) + "\n")


def units(codec: FrameCodec) -> dict[str, str]:
    u = {s.name: s.unit or "1" for m in codec.db.messages for s in m.signals}
    return {**u, "t": "s", **INTERNALS}


__all__ = ["ConfigError", "Scenario", "Runner", "RunResult", "Outcome", "verdict_table", "write_junit", "junit_suite",
           "write_junit_suites", "write_verdict_json", "units"]
