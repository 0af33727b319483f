"""hilsim's LCM logs: read (the simulator's run.lcmlog or one that lcm-logger
recorded), check every channel for sequence gaps, write one CSV per channel.

The message types (package hilsim_lcm) are generated from
rt_core/logger/types/*.lcm by lcm-gen at build time; tools/setup.sh makes the
build's copy importable from the venv, and $HILSIM_LCM_TYPES names another.
"""

from __future__ import annotations

import csv
import importlib
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from ..common.errors import UsageError
from ..common.run_folder import simulator_folder, split_column
from ..common.suggest import nearest_of_many

LOG = "run.lcmlog"  # hilsim's, in its run folder
# Every LCM log event starts with it (LCM's file format; lcm-logger's too).
SYNC_WORD = bytes.fromhex("EDA1DA01")
RUN, CATALOG, SUMMARY = "HILSIM_RUN", "HILSIM_CATALOG", "HILSIM_SUMMARY"
SIGNALS_PREFIX, TIMING_PREFIX, EVENTS = "HILSIM_SIGNALS_", "HILSIM_TIMING_W", "HILSIM_EVENTS"
FRAMES, MESSAGES = "HILSIM_CAN", "HILSIM_MESSAGES"


class LcmLogError(UsageError):
    """A log that cannot be read, or types that are not built."""


def lcm_types() -> ModuleType:
    """The generated hilsim_lcm package: from $HILSIM_LCM_TYPES if set, else as installed."""
    where = os.environ.get("HILSIM_LCM_TYPES")
    if where:
        if not (Path(where) / "hilsim_lcm/__init__.py").is_file():
            raise LcmLogError(f"HILSIM_LCM_TYPES={where}: no generated package hilsim_lcm there "
                              "(expected a folder like build/rt_core/logger/python)")
        if where not in sys.path:
            sys.path.insert(0, where)
    try:
        return importlib.import_module("hilsim_lcm")
    except ModuleNotFoundError as e:
        if e.name != "hilsim_lcm":
            raise  # something it imports is missing: not what the message below says
        raise LcmLogError("the generated LCM types (hilsim_lcm) are not installed in this Python: run "
                          "tools/setup.sh, which builds them and makes them importable from .venv") from None


@dataclass(frozen=True)
class Gap:
    """Records first_seq .. first_seq + count - 1 of a channel are not in the log."""

    first_seq: int
    count: int


@dataclass
class Channel:
    """One channel's records, in the order they were logged."""

    name: str
    kind: str  # signals | timing | events | frames | messages
    messages: list[Any] = field(default_factory=list)
    gaps: list[Gap] = field(default_factory=list)
    offered: int | None = None   # from the summary: records the simulator's producers offered
    dropped: int | None = None   # ... that a full ring dropped
    published: int | None = None

    @property
    def missing(self) -> int:
        return sum(g.count for g in self.gaps)

    @property
    def lost_in_transport(self) -> int | None:
        """Missing records the simulator did publish: lost between it and this log."""
        return None if self.dropped is None else self.missing - self.dropped


@dataclass
class RunLog:
    path: Path
    metadata: Any | None
    catalogs: dict[str, Any]   # signals channel -> signal_catalog_t
    channels: dict[str, Channel]
    summary: Any | None
    other: dict[str, int]      # channels that are not hilsim's (lcm-logger records them all): count


def _kind(channel: str) -> str | None:
    if channel.startswith(SIGNALS_PREFIX):
        return "signals"
    if channel.startswith(TIMING_PREFIX):
        return "timing"
    return {EVENTS: "events", FRAMES: "frames", MESSAGES: "messages"}.get(channel)


def find_gaps(seqs: list[int], offered: int | None) -> list[Gap]:
    """Missing sequence numbers: before the first, between records, and (when
    the summary says how many were offered) after the last."""
    gaps: list[Gap] = []
    expected = 0
    for s in sorted(set(seqs)):
        if s > expected:
            gaps.append(Gap(expected, s - expected))
        expected = s + 1
    if offered is not None and offered > expected:
        gaps.append(Gap(expected, offered - expected))
    return gaps


def log_path(path: Path) -> Path:
    """The LCM log at `path` (or a run or scenario folder's run.lcmlog), checked to be one."""
    path = Path(path)
    if path.is_dir():
        path = simulator_folder(path, LOG) / LOG
    if not path.is_file():
        raise LcmLogError(f"{path}: no such file or folder (expected an LCM log or a run folder)")
    with path.open("rb") as f:
        if f.read(4) != SYNC_WORD:
            raise LcmLogError(f"{path}: not an LCM log (it does not start with LCM's sync word)")
    return path


def read_log(path: Path) -> RunLog:
    """Reads an LCM log; `path` may be a run folder (its run.lcmlog)."""
    import lcm

    path = log_path(path)
    t = lcm_types()
    decoders = {"signals": t.partition_signals_t, "timing": t.step_timing_t, "events": t.run_event_t,
                "frames": t.can_frame_t, "messages": t.model_message_t}
    log = RunLog(path, None, {}, {}, None, {})
    events = lcm.EventLog(str(path), "r")
    for ev in events:
        channel = ev.channel
        try:
            if channel == RUN:
                log.metadata = t.run_metadata_t.decode(ev.data)
            elif channel == CATALOG:
                cat = t.signal_catalog_t.decode(ev.data)
                log.catalogs[cat.channel] = cat
            elif channel == SUMMARY:
                log.summary = t.log_summary_t.decode(ev.data)
            elif (kind := _kind(channel)) is not None:
                log.channels.setdefault(channel, Channel(channel, kind)).messages.append(
                    decoders[kind].decode(ev.data))
            else:
                log.other[channel] = log.other.get(channel, 0) + 1
        except ValueError as e:  # a wrong fingerprint: not the type this channel carries
            raise LcmLogError(f"{path}: event {ev.eventnum} on {channel}: {e}") from e
    events.close()
    if log.summary is not None:
        s = log.summary
        for i, name in enumerate(s.channels):
            ch = log.channels.setdefault(name, Channel(name, _kind(name) or "signals"))
            ch.offered, ch.published, ch.dropped = s.offered[i], s.published[i], s.dropped[i]
    for ch in log.channels.values():
        ch.gaps = find_gaps([m.seq for m in ch.messages], ch.offered)
    return log


def _partitions_of_worker(log: RunLog, worker: int) -> list[str]:
    m = log.metadata
    if m is None:
        return []
    return [p for p, w in zip(m.partitions, m.partition_worker) if w == worker]


def signal_columns(log: RunLog, ch: Channel) -> list[str]:
    """"partition/name [unit]" per value, as in outputs.csv."""
    cat = log.catalogs.get(ch.name)
    width = ch.messages[0].num_values if ch.messages else 0
    if cat is None:  # e.g. lcm-logger started after the run did
        return [f"value{i}" for i in range(width)]
    return [f"{cat.partition}/{n} [{u}]" for n, u in zip(cat.names, cat.units)]


def channel_table(ch: Channel, log: RunLog) -> tuple[list[str], list[list[Any]]]:
    """The header and rows of a channel's CSV."""
    ms = ch.messages
    if ch.kind == "signals":
        head = ["seq", "step", "t_s"] + signal_columns(log, ch)
        return head, [[m.seq, m.step, m.t_s, *m.values] for m in ms]
    if ch.kind == "timing":
        worker = int(ch.name.removeprefix(TIMING_PREFIX))
        parts = _partitions_of_worker(log, worker)
        width = ms[0].num_partitions if ms else len(parts)
        names = parts if len(parts) == width else [f"partition{i}" for i in range(width)]
        head = ["seq", "step", "t_s", "wake_latency_us", "execution_us", "turnaround_us", "overrun"] + \
               [f"{p}_execution_us" for p in names]
        return head, [[m.seq, m.step, m.t_s, m.wake_latency_ns / 1e3, m.execution_ns / 1e3,
                       m.turnaround_ns / 1e3, int(m.overrun), *(ns / 1e3 for ns in m.partition_execution_ns)]
                      for m in ms]
    if ch.kind == "messages":
        head = ["seq", "t_s", "partition", "part", "status", "category", "text"]
        return head, [[m.seq, m.t_s, m.partition, m.part, m.status, m.category, m.text] for m in ms]
    if ch.kind == "frames":  # as candump writes them: ID#DATA
        head = ["seq", "step", "t_s", "direction", "frame"]
        return head, [[m.seq, m.step, m.t_s, "Tx" if m.transmitted else "Rx",
                       f"{m.id:0{8 if m.extended else 3}X}#{m.data[:m.length].hex().upper()}"] for m in ms]
    # Events: the producers' own names; one column per value name seen.
    value_names = list(dict.fromkeys(name for m in ms for name in m.value_names))
    head = ["seq", "step", "t_s", "producer", "kind", "subject", "subject_id", "detail"] + value_names
    return head, [[m.seq, m.step, m.t_s, m.producer, m.kind, m.subject, f"0x{m.subject_id:X}" if m.subject_id else "",
                   m.detail, *(event_values(m).get(name, "") for name in value_names)] for m in ms]


def event_values(message: Any) -> dict[str, float]:
    """A run_event_t's values by name."""
    return dict(zip(message.value_names, message.values))


def write_csvs(log: RunLog, out_dir: Path) -> list[Path]:
    """One CSV per channel (CHANNEL.csv) and channels.csv with each channel's
    records, gaps and where the missing ones went."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for ch in log.channels.values():
        head, rows = channel_table(ch, log)
        p = out_dir / f"{ch.name}.csv"
        with p.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(head)
            w.writerows(rows)
        written.append(p)
    p = out_dir / "channels.csv"
    with p.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["channel", "records", "offered", "missing", "gaps", "dropped_in_ring", "lost_in_transport",
                    "first_gap_seq"])
        for ch in log.channels.values():
            w.writerow([ch.name, len(ch.messages), _blank(ch.offered), ch.missing, len(ch.gaps),
                        _blank(ch.dropped), _blank(ch.lost_in_transport),
                        ch.gaps[0].first_seq if ch.gaps else ""])
    written.append(p)
    return written


def _blank(v: int | None) -> Any:
    return "" if v is None else v


def steps_line(log: RunLog) -> str:
    """The steps done (the summary's count: a run may stop early) of those planned."""
    planned = log.metadata.steps
    if log.summary is None:
        return f"{planned} steps planned, how many were done is unknown (no HILSIM_SUMMARY record)"
    return f"{log.summary.steps_done} of {planned} steps done"


def gap_report(log: RunLog) -> str:
    """A table of every channel's records and gaps, for people."""
    lines = [f"LCM log {log.path}: " + (f"{log.metadata.config_file}, {log.metadata.mode}, {steps_line(log)}"
                                        if log.metadata else "no HILSIM_RUN record")]
    lines.append(f"  {'channel':<28}{'records':>9}{'missing':>9}{'gaps':>6}{'ring drops':>12}{'transport':>11}")
    for ch in log.channels.values():
        lost = ch.lost_in_transport
        lines.append(f"  {ch.name:<28}{len(ch.messages):>9}{ch.missing:>9}{len(ch.gaps):>6}"
                     f"{'?' if ch.dropped is None else ch.dropped:>12}{'?' if lost is None else lost:>11}")
    if log.summary is None:
        lines.append("  no HILSIM_SUMMARY record (the run or the recording ended early): "
                     "records missing after each channel's last are not counted")
    for name, n in log.other.items():
        lines.append(f"  also {n} events on {name} (not hilsim's)")
    return "\n".join(lines)


def signal_series(log: RunLog, name: str) -> tuple[str, str, np.ndarray, np.ndarray]:
    """(label, unit, t, y) of a signal named "partition/port" (as in outputs.csv)."""
    known = []
    for ch in log.channels.values():
        if ch.kind != "signals":
            continue
        for i, col in enumerate(signal_columns(log, ch)):
            label, unit = split_column(col)
            known.append(label)
            if label == name:
                t = np.array([m.t_s for m in ch.messages])
                y = np.array([m.values[i] for m in ch.messages])
                return label, unit, t, y
    raise KeyError(f"no signal {name!r} in {log.path}" + nearest_of_many(name, known, "signals", "PARTITION/PORT"))


def holds_channel(path: Path, channel: str) -> bool:
    """Whether the LCM log at `path` (or a run folder's) has a record on `channel`: read up to the first."""
    import lcm

    events = lcm.EventLog(str(log_path(path)), "r")
    try:
        return any(ev.channel == channel for ev in events)
    finally:
        events.close()


@dataclass
class BusFrames:
    """The frames of a log's HILSIM_CAN channel, one array entry per frame, in log order."""

    t_s: np.ndarray          # simulated time of the step each counts at
    id: np.ndarray
    extended: np.ndarray
    transmitted: np.ndarray  # by the simulator; else received
    length: np.ndarray
    data: np.ndarray         # (n, 8) bytes, 0 past each length
    dropped: int | None      # frames a full ring dropped (the summary's), None without one


def bus_frames(path: Path) -> BusFrames | None:
    """The CAN frames the simulator sent and received, from its LCM log; None when the log has
    none (a run without the CAN bridge). Reads that channel (and the summary) only."""
    import lcm

    t = lcm_types()
    frames, dropped = [], None
    events = lcm.EventLog(str(log_path(path)), "r")
    try:
        for ev in events:
            if ev.channel == FRAMES:
                frames.append(t.can_frame_t.decode(ev.data))
            elif ev.channel == SUMMARY:
                s = t.log_summary_t.decode(ev.data)
                dropped = dict(zip(s.channels, s.dropped)).get(FRAMES)
    finally:
        events.close()
    if not frames and dropped is None:
        return None
    return BusFrames(t_s=np.array([m.t_s for m in frames], dtype=float),
                     id=np.array([m.id for m in frames], dtype=np.uint32),
                     extended=np.array([m.extended for m in frames], dtype=bool),
                     transmitted=np.array([m.transmitted for m in frames], dtype=bool),
                     length=np.array([m.length for m in frames], dtype=np.uint8),
                     data=np.frombuffer(b"".join(bytes(m.data) for m in frames), dtype=np.uint8).reshape(-1, 8),
                     dropped=dropped)


def wall_clock(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(simulated time [s], wall time [s since the run's first record]) of
    worker 0's step records: the LCM log stamps each event when the logger
    thread publishes it, so the wall time is good to its drain period
    (logging.drain_period_s). Reads that one channel only."""
    import lcm

    step = lcm_types().step_timing_t
    t_s, utime_us = [], []
    events = lcm.EventLog(str(log_path(path)), "r")
    try:
        for ev in events:
            if ev.channel == TIMING_PREFIX + "0":
                t_s.append(step.decode(ev.data).t_s)
                utime_us.append(ev.timestamp)
    finally:
        events.close()
    wall_s = (np.array(utime_us, dtype=np.int64) - (utime_us[0] if utime_us else 0)) / 1e6
    return np.array(t_s), wall_s
