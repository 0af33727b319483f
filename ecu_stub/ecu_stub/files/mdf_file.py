"""run.mf4: a run folder as ASAM MDF 4.10, the measurement format asammdf,
CANape, INCA and CANalyzer open. Written after the run from the folder's
files, never on the real-time path:

- one channel group per partition: every output of outputs.csv at the trace
  rate, its unit, a comment naming the partition and the port;
- one channel group per worker: its step timing of step_timing.csv;
- `wall_time`: the wall clock against simulated time, from the LCM log;
- the CAN bus as MDF4 bus logging (CAN_DataFrame, the DBC attached), which
  a tool decodes with the DBC: in a scenario folder from bus.blf, in a run
  folder from the frames the simulator's CAN bridge logged (HILSIM_CAN).

The time base of every group is the simulated time."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
from asammdf import MDF, Signal
from asammdf.blocks.source_utils import Source
from asammdf.blocks.v4_constants import BUS_TYPE_CAN, SOURCE_BUS, SOURCE_OTHER

from .bus_files import BLF, read_bus, simulated_times
from ..bus.frames import FrameCodec
from .lcm_log import FRAMES, LOG, BusFrames, bus_frames, holds_channel, wall_clock
from ..common.run_folder import RunFolderError, load_report, load_trace, simulator_folder, split_column, write_whole

MDF_VERSION = "4.10"

# ASAM MDF 4 bus logging, CAN data frames: the record layout the standard
# names (CAN_DataFrame.<member>), classic CAN's 8 data bytes.
CAN_DATA_FRAME = np.dtype([
    ("CAN_DataFrame.BusChannel", "<u1"),
    ("CAN_DataFrame.ID", "<u4"),
    ("CAN_DataFrame.IDE", "<u1"),
    ("CAN_DataFrame.DLC", "<u1"),
    ("CAN_DataFrame.DataLength", "<u1"),
    ("CAN_DataFrame.DataBytes", "(8,)u1"),
    ("CAN_DataFrame.Dir", "<u1"),
])


def _source(name: str, path: str, bus: bool = False) -> Source:
    return Source(name=name, path=path, comment="", source_type=SOURCE_BUS if bus else SOURCE_OTHER,
                  bus_type=BUS_TYPE_CAN if bus else 0)


def _outputs(mdf: MDF, sim: Path) -> None:
    trace = load_trace(sim)
    # "partition/port", or the port alone where the run names its columns so (trace.column_names: port_unit,
    # as hilsim simulate does): then one group holds them all.
    labels = [split_column(c)[0].rpartition("/")[::2] for c in trace.columns]
    ports = [port for _, port in labels]
    by_partition: dict[str, list[Signal]] = {}
    for i, (column, (partition, port)) in enumerate(zip(trace.columns, labels)):
        # A port's name carries its component ("airpath.p_im"), so it names the channel; one that
        # two partitions share takes the partition's name too, as tools look channels up by name.
        name = port if ports.count(port) == 1 else f"{partition}.{port}"
        of = f" of partition {partition}" if partition else ""
        by_partition.setdefault(partition, []).append(Signal(
            samples=trace.values[:, i], timestamps=trace.time_s, name=name, unit=split_column(column)[1],
            comment=f"output {port}{of} (outputs.csv column '{column}')"))
    for partition, signals in by_partition.items():
        group = f"partition {partition}" if partition else "outputs"
        mdf.append(signals, acq_name=group, acq_source=_source(partition or "outputs", f"hilsim {group}"),
                   comment=f"{group}: its outputs at the trace rate, simulated time")


# step_timing.csv's columns per worker: what each measures. Without releases (as fast as possible,
# lock-step) there is no wake latency and the turnaround is the execution: only that is written.
TIMING = {"wake_latency": "release to wake-up", "execution": "wake-up to end of step",
          "turnaround": "release to end of step"}


def _step_timing(mdf: MDF, sim: Path, report: dict) -> None:
    import pandas as pd  # asammdf's own dependency: a C parser for a table of every step

    path = sim / "step_timing.csv"
    if not path.is_file():
        return
    kinds = list(TIMING) if report.get("mode") == "realtime" else ["execution"]
    columns = {(w, k): f"w{w} {k} [us]" for w in range(len(report.get("workers", []))) for k in kinds}
    try:
        table = pd.read_csv(path)  # a worker that ended early leaves its later cells empty: NaN
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
        raise RunFolderError(f"{path}: not a step timing table ({e})") from None
    missing = [c for c in ("step", *columns.values()) if c not in table.columns]
    if missing:
        raise RunFolderError(f"{path}:1: expected the columns step, {', '.join(columns.values())}; "
                             f"missing {', '.join(missing)}")
    try:
        numbers = {c: table[c].to_numpy(dtype=float) for c in ("step", *columns.values())}
    except ValueError as e:
        raise RunFolderError(f"{path}: expected numbers in every column ({e})") from None
    # Steps count from the run's start, as outputs.csv's time does (a run from a saved state too).
    t_s = numbers["step"] * float(report["communication_step_s"])
    for w, worker in enumerate(report.get("workers", [])):
        signals = []
        for kind in kinds:
            values = numbers[columns[(w, kind)]]
            done = ~np.isnan(values)
            signals.append(Signal(samples=values[done], timestamps=t_s[done], name=f"w{w}.{kind}", unit="us",
                                  comment=f"worker {w} (core {worker.get('core')}, partitions "
                                          f"{', '.join(worker.get('partitions', []))}): {TIMING[kind]} of each "
                                          "communication step"))
        mdf.append(signals, acq_name=f"worker {w} step timing", acq_source=_source(f"w{w}", "hilsim executive"),
                   comment=f"worker {w}: its step timing of step_timing.csv, at the step's simulated time")


def _wall_time(mdf: MDF, sim: Path, report: dict) -> None:
    log = sim / LOG
    if not log.is_file():
        return
    t_s, wall_s = wall_clock(log)
    if not len(t_s):
        return
    drain_s = report.get("logging", {}).get("drain_period_s")
    mdf.append([Signal(samples=wall_s, timestamps=t_s, name="wall_time", unit="s",
                       comment="wall-clock time since the run's first logged step, as the LCM log stamped "
                               f"worker 0's step records (good to the logger's drain period, {drain_s} s)")],
               acq_name="wall clock", acq_source=_source("lcm log", str(log.name)),
               comment="wall-clock time against simulated time")


def _recorded(frames: list) -> np.ndarray:
    records = np.zeros(len(frames), dtype=CAN_DATA_FRAME)
    for r, m in zip(records, frames):
        r["CAN_DataFrame.ID"] = m.arbitration_id
        r["CAN_DataFrame.IDE"] = int(m.is_extended_id)
        r["CAN_DataFrame.DLC"] = r["CAN_DataFrame.DataLength"] = len(m.data)
        r["CAN_DataFrame.DataBytes"][:len(m.data)] = list(m.data)
        r["CAN_DataFrame.Dir"] = 0 if m.is_rx else 1
    return records


def _logged(bus: BusFrames) -> tuple[np.ndarray, np.ndarray]:
    records = np.zeros(len(bus.t_s), dtype=CAN_DATA_FRAME)
    records["CAN_DataFrame.ID"] = bus.id
    records["CAN_DataFrame.IDE"] = bus.extended
    records["CAN_DataFrame.DLC"] = records["CAN_DataFrame.DataLength"] = bus.length
    records["CAN_DataFrame.DataBytes"] = bus.data
    records["CAN_DataFrame.Dir"] = bus.transmitted  # 1: Tx, 0: Rx, from the simulator's side
    # In real time a received frame counts at the step the bridge read it, which may be a tick or
    # two past those it is still sending: a time base must not run backwards.
    order = np.argsort(bus.t_s, kind="stable")
    return records[order], bus.t_s[order]


def bus_source(folder: Path) -> Path | None:
    """Where run.mf4's bus logging of `folder` comes from: the scenario recorder's bus.blf, else the
    simulator's LCM log where it holds the CAN bridge's frames; None: neither."""
    if (folder / BLF).is_file():
        return folder / BLF
    log = simulator_folder(folder) / LOG
    return log if log.is_file() and holds_channel(log, FRAMES) else None


def _bus(mdf: MDF, folder: Path, sim: Path, dbc: Path, interface: str) -> None:
    """The scenario recorder's bus.blf where the folder has one, else the frames the simulator's
    CAN bridge sent and received (its LCM log's HILSIM_CAN); neither, no bus logging."""
    frames = read_bus(folder)
    bus = bus_frames(sim / LOG) if frames is None and (sim / LOG).is_file() else None
    if frames is None and bus is None:
        return
    codec = FrameCodec(dbc)  # a bad DBC named as such, before its bytes are read for the attachment
    if frames is not None:
        records, t_s = _recorded(frames), simulated_times(codec, frames)
        what = "every data frame on the bus as the scenario's recorder received it (bus.blf)"
    else:
        records, t_s = _logged(bus)
        lost = f"; {bus.dropped} more that the logger's full ring dropped" if bus.dropped else ""
        what = (f"every frame the simulator's CAN bridge sent and every command frame it received ({LOG}, "
                f"{FRAMES}{lost})")
    data = dbc.read_bytes()
    mdf.append(Signal(samples=records, timestamps=t_s, name="CAN_DataFrame",
                      comment=f"{what}, decoded by {dbc.name}",
                      attachment=(data, dbc.name, hashlib.md5(data).digest()),
                      source=_source(interface, f"SocketCAN {interface}", bus=True)),
               acq_name="CAN bus", comment="CAN bus logging (ASAM MDF4 CAN_DataFrame), simulated time")


def write_mdf(folder: Path, dbc: Path) -> Path:
    """Writes `folder`/run.mf4 (whole or not at all) and returns its path."""
    sim = simulator_folder(folder)
    report = load_report(sim)
    model = report.get("model", {})
    with MDF(version=MDF_VERSION) as mdf:
        mdf.header.comment = (f"hilsim run of {report.get('config')}: model {model.get('name')} "
                              f"({model.get('layout')}), coupling {report.get('coupling')}, mode "
                              f"{report.get('mode')}, communication step {report.get('communication_step_s')} s, "
                              f"ended {report.get('end')}")
        _outputs(mdf, sim)
        _step_timing(mdf, sim, report)
        _wall_time(mdf, sim, report)
        # BLF keeps a channel number, not the interface's name: the simulator's report has that.
        _bus(mdf, folder, sim, dbc, report.get("can", {}).get("interface", "can"))
        return write_whole(folder / "run.mf4", lambda part: mdf.save(part, overwrite=True, compression=2))
