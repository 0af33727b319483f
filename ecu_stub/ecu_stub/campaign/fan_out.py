"""A campaign's fan-out on Dask: a LocalCluster of worker processes, or an
existing scheduler; one task per run that has no result yet, progress from
the futures, every finished run's record written into its folder as it
arrives (so Ctrl-C, a dead worker or a crash lose only what was running)."""

from __future__ import annotations

import sys
import time
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from ..common.errors import UsageError
from ..common.run_folder import write_whole
from .spec import RunSpec
from .run import ERROR, PASS, RunRecord, dask_setup, log_tail, run_one, stop_runs

RECORD = "campaign_run.json"  # in each run folder: its record, with the hash of its inputs
# The Dask worker resource a run takes: one per worker, so the scheduler gives a worker a run only
# when it has none (Dask would otherwise queue runs on a worker, and they would die with it).
RESOURCE = "hilsim_run"


class ClusterError(UsageError):
    """An existing Dask cluster that cannot run a campaign (exit 2: --scheduler names the wrong
    one); the message says what to do."""


def finished(spec: RunSpec) -> RunRecord | None:
    """The run's record, if one exists for the same inputs and has a verdict (an ERROR runs again)."""
    try:
        record = RunRecord.from_json((Path(spec.folder) / RECORD).read_text())
    except (OSError, ValueError, TypeError):
        return None
    return record if record.inputs_hash == spec.inputs_hash and record.status != ERROR else None


def _keep(spec: RunSpec, record: RunRecord) -> None:
    folder = Path(spec.folder)
    folder.mkdir(parents=True, exist_ok=True)  # a worker on another host wrote its folder there
    write_whole(folder / RECORD, lambda part: part.write_text(record.to_json()))  # whole, whenever Ctrl-C comes


class Progress:
    """One line: a bar, runs done, failed, running, and the time left at the pace so far. Redrawn in
    place on a terminal; elsewhere (a log) printed once per finished run."""

    def __init__(self, total: int, stream: TextIO = sys.stderr) -> None:
        self.total, self.stream = total, stream
        self.tty = stream.isatty()
        self.start = time.monotonic()
        self.done = self.failed = 0

    def line(self, running: int) -> str:
        width = 30
        fill = width * self.done // max(self.total, 1)
        elapsed = time.monotonic() - self.start
        left = (f"~{_duration(elapsed / self.done * (self.total - self.done))} left" if self.done and self.done < self.total
                else "done" if self.done == self.total else "time left after the first run")
        return (f"[{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total} done, {self.failed} failed, "
                f"{running} running, {_duration(elapsed)} so far, {left}")

    def finished_one(self, record: RunRecord, running: int) -> None:
        self.done += 1
        self.failed += record.status != PASS
        if self.tty:
            self.stream.write("\r\033[K")
        self.stream.write(f"  {record.status:5} {record.run_id} ({record.wall_s:.1f} s)"
                          + (f": {record.detail}" if record.detail else "") + "\n")
        self.draw(running, force=True)

    def draw(self, running: int, force: bool = False) -> None:
        if self.tty:
            self.stream.write("\r\033[K" + self.line(running))
        elif force:
            self.stream.write(self.line(running) + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")


def _duration(s: float) -> str:
    return f"{s:.0f} s" if s < 120 else f"{s / 60:.1f} min"


def _lost(spec: RunSpec, e: BaseException) -> RunRecord:
    """A run Dask could not finish: its worker died (KilledWorker) or the task raised."""
    what = (f"its worker died while running it ({type(e).__name__}: {e})" if type(e).__name__ == "KilledWorker"
            else f"{type(e).__name__}: {e}")
    return RunRecord(spec.run_id, spec.inputs_hash, ERROR, 0.0, what, log_tail=log_tail(Path(spec.folder)))


def fan_out(todo: list[RunSpec], *, scheduler: str | None, workers: int,
            run: Callable[[RunSpec], RunRecord] = run_one, stream: TextIO = sys.stderr) -> tuple[list[RunRecord], bool]:
    """Runs `todo` on Dask; returns the records of the runs that finished and whether it was
    interrupted (Ctrl-C: the runs not started are cancelled; on a local cluster the running ones
    stop with it, each ended and cleaned up before the cluster closes, on an existing one they
    finish on their workers; the finished ones are kept)."""
    import dask
    from distributed import Client, LocalCluster, wait

    records: list[RunRecord] = []
    if not todo:
        return records, False
    cluster = client = None
    futures: dict = {}
    progress = Progress(len(todo), stream)
    interrupted = False
    try:
        if scheduler:
            client = Client(scheduler, timeout=60)
            client.wait_for_workers(1, timeout=120)
            if not any(RESOURCE in w.get("resources", {}) for w in client.scheduler_info()["workers"].values()):
                raise ClusterError(f"the workers of {scheduler} offer no '{RESOURCE}' resource: start each with "
                                   f"'dask worker {scheduler} --nthreads 1 --resources {RESOURCE}=1'")
        else:
            # A run's simulator is a child process, so one thread per worker, holding one run at a time
            # (RESOURCE). A worker that dies has that run recorded, not retried elsewhere
            # (allowed-failures 0). No memory limit: a run's memory is mostly its simulator's. No
            # profiler: it samples the task thread's stack each 10 ms under the GIL that the run's
            # bench and ECU need at every tick (bench/results.md: a hint, one sample each way).
            # Preloaded, dask_setup's module leaves Ctrl-C to this client (stop_runs).
            with dask.config.set({"distributed.scheduler.allowed-failures": 0,
                                  "distributed.worker.profile.enabled": False}):
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                       dashboard_address=None, memory_limit=0, silence_logs=40,
                                       resources={RESOURCE: 1}, preload=[dask_setup.__module__])
                client = Client(cluster)
        # Keys of this invocation only: two campaigns (or a rerun) on one scheduler never share a task.
        tag = uuid.uuid4().hex[:8]
        futures = {client.submit(run, spec, key=f"hilsim-run-{spec.run_id}-{tag}", pure=False,
                                 resources={RESOURCE: 1}): spec for spec in todo}
        pending = set(futures)
        while pending:
            try:
                done, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
            except TimeoutError:
                done = set()
            ours = {f.key for f in pending}
            running = sum(k in ours for keys in client.processing().values() for k in keys)
            for f in done:
                spec = futures[f]
                record = (f.result() if f.status == "finished" else
                          _lost(spec, f.exception() if f.status == "error" else RuntimeError(f"task {f.status}")))
                _keep(spec, record)
                records.append(record)
                progress.finished_one(record, running)
            progress.draw(running)
    except KeyboardInterrupt:
        interrupted = True
        if client is not None:
            client.cancel([f for f in futures if not f.done()])
            if cluster is not None:  # ours: its running runs end now (a worker that died has none)
                client.run(stop_runs, on_error="ignore")
    finally:
        progress.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    return records, interrupted


__all__ = ["fan_out", "finished", "Progress", "RECORD", "RESOURCE", "ClusterError"]
