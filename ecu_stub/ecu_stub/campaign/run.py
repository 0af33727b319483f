"""One campaign run on a Dask worker: a CPU slot of its own on this host (a
lock file per slot, so runs of any worker or campaign here never share
CPUs), a vcan interface of its own created for the run, and the scenario run
in lock-step as `ecu-stub scenario --lockstep` runs it (the bench and the ECU
in this process's thread and the simulator, a child, all on the slot's CPUs). The result is
the run folder, as `ecu-stub scenario` writes it, plus a RunRecord for the
table. A Ctrl-C of the campaign is its client's: on a local cluster it stops
the worker's run through stop_runs, which returns once the run has ended."""

from __future__ import annotations

import asyncio
import fcntl
import json
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import threading
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import IO, TextIO

from .spec import RunSpec, pinned_workers
from ..bus.frames import FrameCodec
from ..common.errors import EnvironmentFailure
from ..scenario.result import RunResult
from ..scenario.runner import Runner, Simulator, socketcan
from ..scenario.schema import Scenario
from ..scenario.verdict import verdict_table
from ..scenario.files import write_scenario_files

PASS, FAIL, ERROR = "PASS", "FAIL", "ERROR"  # ERROR: no verdict (the run broke, timed out, or its worker died)
LOG_TAIL_CHARS = 4000


def log_tail(folder: Path) -> str:
    """The end of a run's run.log (what a record carries of it), "" if it has none."""
    log = folder / "run.log"
    return log.read_text()[-LOG_TAIL_CHARS:] if log.exists() else ""


@dataclass
class RunRecord:
    run_id: str
    inputs_hash: str
    status: str
    wall_s: float
    detail: str                      # the first failed outcome, or what broke
    outcomes: list[dict] = field(default_factory=list)  # scenario.Outcome's fields, deciding value included
    log_tail: str = ""
    host: str = ""
    channel: str = ""
    cpus: list[int] = field(default_factory=list)

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=1) + "\n"

    @staticmethod
    def from_json(text: str) -> RunRecord:
        return RunRecord(**json.loads(text))


class RunError(EnvironmentFailure):
    """The run could not be set up (no CPU slot, no vcan): recorded as ERROR with this text (and,
    from the CLI's check of the vcan, exit 3)."""


class Interrupted(Exception):
    """The campaign was interrupted (stop_runs): the run ends with no verdict, and its client,
    which cancelled it, keeps nothing of it."""


class _WorkerRun:
    """This worker process's run (one at a time: fan_out's RESOURCE) and whether its campaign was
    interrupted: what stop_runs, on the worker's event loop, acts on while the run holds the
    worker's one thread."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.interrupted = False
        self.simulator: subprocess.Popen[bytes] | None = None
        self.ended = threading.Event()
        self.ended.set()

    def check(self) -> None:
        if self.interrupted:
            raise Interrupted("the campaign was interrupted")

    @contextmanager
    def running(self) -> Iterator[None]:
        """A run's time on this worker, from its start to its last file; none once interrupted."""
        with self.lock:
            self.check()
            self.ended.clear()
        try:
            yield
        finally:
            with self.lock:
                self.simulator = None
                self.ended.set()


_THIS_WORKER = _WorkerRun()


def dask_setup(worker: object) -> None:
    """Each worker of fan_out's local cluster as it starts (this module is its preload): Ctrl-C
    at the terminal reaches the whole process group, but it is the client's to act on
    (stop_runs); a worker it killed would leave its run's simulator orphaned and its vcan behind."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


async def stop_runs() -> None:
    """The campaign's Ctrl-C in each worker of its local cluster (Client.run): the run going on
    stops as Ctrl-C stops its simulator (SIGINT: hilsim ends the run and writes its report), none
    starts after; returns once the run has ended (its simulator waited for, its vcan removed, its
    CPU slot given back), so that the cluster closes idle workers."""
    w = _THIS_WORKER
    with w.lock:
        w.interrupted = True
        if w.simulator is not None and w.simulator.poll() is None:
            w.simulator.send_signal(signal.SIGINT)
    await asyncio.to_thread(w.ended.wait)


@dataclass(frozen=True)
class _WorkerSimulator(Simulator):
    """hilsim as a campaign's worker starts it: where stop_runs finds it, and never once the
    campaign was interrupted."""

    def start(self, out: Path, stdout: IO[str], pace: list[str]) -> subprocess.Popen[bytes]:
        with _THIS_WORKER.lock:
            _THIS_WORKER.check()
            _THIS_WORKER.simulator = super().start(out, stdout, pace)
            return _THIS_WORKER.simulator


def _lock_all(folder: Path, cpus: list[int]) -> list[TextIO] | None:
    """An flock on each CPU's file, all or none."""
    held: list[TextIO] = []
    for cpu in cpus:
        f = (folder / f"cpu{cpu}.lock").open("w")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.close()
            for g in held:
                g.close()
            return None
        held.append(f)
    return held


@contextmanager
def cpu_slot(cpus_per_run: int, wait_s: float) -> Iterator[list[int]]:
    """k = cpus_per_run CPUs of this host for one run: slot s is CPUs [s*k, (s+1)*k) of the ones this
    thread may use, taken only when every one of them is free, through an flock per CPU (so runs of
    any worker or campaign here, whatever their k, never share one); released when the run (or its
    worker) ends. Waits while no slot is free."""
    cpus = sorted(os.sched_getaffinity(0))
    slots = [cpus[s * cpus_per_run:(s + 1) * cpus_per_run] for s in range(max(1, len(cpus) // cpus_per_run))]
    # Machine-local: /dev/shm is a tmpfs on every Linux host (a shared /tmp would share the locks).
    shm = Path("/dev/shm")
    folder = (shm if shm.is_dir() and os.access(shm, os.W_OK) else Path(tempfile.gettempdir())) / "hilsim-campaign-cpus"
    folder.mkdir(exist_ok=True)
    deadline = time.monotonic() + wait_s
    while True:
        for slot in slots:
            held = _lock_all(folder, slot)
            if held is None:
                continue
            try:
                yield slot
            finally:
                for f in held:
                    f.close()
            return
        _THIS_WORKER.check()  # a run waiting for a slot stops waiting
        if time.monotonic() > deadline:
            raise RunError(f"no {cpus_per_run} free CPUs on {socket.gethostname()} within {wait_s:g} s "
                           f"({len(slots)} slots, all taken)")
        time.sleep(0.2)


def _ip(*args: str) -> subprocess.CompletedProcess[str]:
    try:
        return subprocess.run(["ip", *args], capture_output=True, text=True, timeout=30)
    except FileNotFoundError:
        raise RunError("no 'ip' command on this worker (iproute2): it creates each run's vcan") from None


@contextmanager
def vcan(name: str) -> Iterator[str]:
    """A vcan interface for one run, made fresh (no frames of an earlier run) and removed after it."""
    if _ip("link", "show", name).returncode == 0:
        _ip("link", "del", name)
    r = _ip("link", "add", "dev", name, "type", "vcan")
    if r.returncode != 0 and os.geteuid() == 0:
        subprocess.run(["modprobe", "vcan"], capture_output=True)
        r = _ip("link", "add", "dev", name, "type", "vcan")
    if r.returncode != 0:
        raise RunError(f"cannot create the run's CAN interface {name} on {socket.gethostname()}: {r.stderr.strip()}. "
                       "A campaign's workers make a vcan per run: they need root (CAP_NET_ADMIN) and the vcan "
                       "module; a host without SocketCAN runs the campaign in the guest harness (tools/campaign.sh)")
    _ip("link", "set", "up", name)
    try:
        yield name
    finally:
        _ip("link", "del", name)


@contextmanager
def pinned(cpus: list[int]) -> Iterator[None]:
    """This thread (the run's bench and ECU) on the slot's CPUs, and with it the simulator it
    starts, which inherits the mask; the worker thread's own mask again after the run."""
    before = os.sched_getaffinity(0)  # pid 0 on Linux: the calling thread
    os.sched_setaffinity(0, cpus)
    try:
        yield
    finally:
        os.sched_setaffinity(0, before)


# How long the simulator waits at a tick for the ECU's answer. The ECU is this worker's own, not a
# controller that may fall silent; under load (a worker starting beside another, a guest)
# its thread can wait longer than the 1 s default for a CPU.
LOCKSTEP_TIMEOUT_S = 30


def simulator_settings(spec: RunSpec, cpus: list[int]) -> tuple[str, ...]:
    """The variation's settings, then the slot's pinning (the simulator's workers and its CAN
    thread) and the lock-step wait; none of those decides a lock-step result."""
    return (*spec.sim_settings, pinned_workers(spec.partitions, cpus), f"can.cpu={cpus[-1]}",
            f"can.lockstep_timeout_s={LOCKSTEP_TIMEOUT_S}")


def judged(record: RunRecord, result: RunResult, timeout_s: float) -> None:
    """The record's status from a finished run: its verdict, or ERROR where there is none to trust."""
    record.outcomes = [asdict(o) for o in result.outcomes]
    failed = next((o for o in result.outcomes if o.judged and not o.passed), None)
    record.detail = f"{failed.name}: {failed.detail}" if failed else ""
    if result.timed_out:
        record.status, record.detail = ERROR, f"timed out after {timeout_s:g} s (the campaign's timeout_s)"
    elif result.report is None or result.simulator_rc < 0:
        # Killed (the OOM killer, a signal) or gone without a report: no verdict, run it again.
        record.status = ERROR
        record.detail = (f"the simulator ended with exit code {result.simulator_rc} "
                         f"{'and no report' if result.report is None else '(killed by a signal)'}")
    elif result.report.get("end") == "stopped":
        # A Ctrl-C (or a kill) that reached the simulator: its run was cut short, not judged.
        record.status, record.detail = ERROR, "the simulator was stopped by a signal before the run's end"
    else:
        record.status = PASS if result.passed else FAIL


def run_one(spec: RunSpec) -> RunRecord:
    """Runs one campaign run in this worker process (its imports paid once per worker, not per run)
    and says how it went; raises nothing a run can cause."""
    start = time.monotonic()
    record = RunRecord(spec.run_id, spec.inputs_hash, ERROR, 0.0, "", host=socket.gethostname())
    try:
        with _THIS_WORKER.running():
            _run(spec, record)
    except Interrupted as e:
        record.detail = f"{e} before the run started"
    record.wall_s = time.monotonic() - start
    return record


def _run(spec: RunSpec, record: RunRecord) -> None:
    """The run into its folder and `record`."""
    folder = Path(spec.folder)
    shutil.rmtree(folder, ignore_errors=True)  # what an earlier, broken try left
    folder.mkdir(parents=True)
    log = folder / "run.log"
    with log.open("w") as out:
        try:
            with cpu_slot(spec.cpus_per_run, spec.timeout_s) as cpus, vcan(f"hcamp{cpus[0]}") as channel, \
                    pinned(cpus):
                record.channel, record.cpus = channel, cpus
                codec = FrameCodec(spec.dbc)
                scenario = Scenario.load(spec.scenario, codec)
                if spec.calibration_yaml:
                    (folder / "calibration.yaml").write_text(spec.calibration_yaml)
                    scenario = replace(scenario, calibration=folder / "calibration.yaml")
                settings = simulator_settings(spec, cpus)
                out.write(f"{spec.run_id} on {record.host}, {channel}, CPUs {cpus}: {spec.scenario} in lock-step\n"
                          + "".join(f"  --sim-set {s}\n" for s in settings))
                out.flush()
                result = Runner(scenario, codec, folder, open_bus=socketcan(channel), realtime_factor=1.0,
                                simulator=_WorkerSimulator(Path(spec.hilsim), scenario, settings, channel),
                                emulated=spec.emulated, lockstep=True, timeout_s=spec.timeout_s).run()
                _THIS_WORKER.check()  # a run the campaign's Ctrl-C stopped: no files, nothing to judge
                write_scenario_files(result, codec, folder, plot=spec.run_plots == "all"
                                     or (spec.run_plots == "failed" and not result.passed))
            out.write((folder / "sim/stdout.txt").read_text() + "ECU log:\n"
                      + "".join(f"  {line}\n" for line in result.ecu_log) + verdict_table(result) + "\n")
            judged(record, result, spec.timeout_s)
        except Exception as e:  # noqa: BLE001 - whatever broke the run is its record, the campaign goes on
            record.detail = f"{type(e).__name__}: {e}"
            out.write(traceback.format_exc())
    record.log_tail = log_tail(folder)


__all__ = ["RunRecord", "RunError", "Interrupted", "run_one", "stop_runs", "PASS", "FAIL", "ERROR"]
