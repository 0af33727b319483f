"""ecu-stub: command-line entry point."""

from __future__ import annotations

import argparse
import os
import signal
import socket
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from . import __version__
from .engine_plots import plot_engine
from .lcm_log import LcmLogError, gap_report, read_log, signal_series, write_csvs
from .plotting import PANELS_PER_PAGE, plot_series, plot_timing, trace_series
from .run_folder import RunFolderError, load_report, load_trace, simulator_folder
from .summary import deadline_table
from .yaml_file import ConfigError

# Defaults inside the source tree (the package is installed editable from it).
REPO = Path(__file__).resolve().parents[2]
DBC = REPO / "configs/engine.dbc"
RUN_DIR_HELP = "a hilsim run folder or an ecu-stub scenario folder (its sim/)"


class UsageError(Exception):
    """A bad argument: exit 2, as hilsim's bad usage."""


class OutputError(Exception):
    """An output path this process cannot write: exit 3, as hilsim's unwritable --out."""


def output_dir(path: Path) -> Path:
    """Creates the folder `path` (and its parents) and checks that it can be written,
    before any work that would be lost."""
    if path.exists() and not path.is_dir():  # exit 3, as a file further up is (mkdir's ENOTDIR below)
        raise OutputError(f"cannot create the output folder {path}: a file is there")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"cannot create the output folder {path}: {e.strerror}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write in the output folder {path}: permission denied")
    return path


@contextmanager
def output_dir_left_only_if_used(path: Path) -> Iterator[Path]:
    """output_dir(path) for a command that may yet be refused (no SocketCAN, a bad campaign): the
    folders it made are removed again when the command fails before it wrote into them."""
    made = [p for p in (path, *path.parents) if not p.exists()]  # the deepest first
    output_dir(path)
    try:
        yield path
    except BaseException:
        for folder in made:
            try:
                folder.rmdir()
            except OSError:  # the command wrote there: what it left stays, and the folders above it
                break
        raise


def output_file(path: Path) -> Path:
    """Makes the folder of the file `path`, which must not be a folder itself."""
    if path.is_dir():
        raise UsageError(f"{path}: a folder (expected a file name, e.g. {path / 'plot.png'})")
    try:
        output_dir(path.parent)
    except OutputError as e:
        raise OutputError(f"cannot write {path}: {e}") from None
    return path


def _summary(args: argparse.Namespace) -> int:
    print(deadline_table(load_report(simulator_folder(args.run_dir))))
    return 0


def _plot(args: argparse.Namespace) -> int:
    sim = simulator_folder(args.run_dir, "outputs.csv")
    try:
        series = trace_series(load_trace(sim), args.column or None)
    except KeyError as e:
        raise UsageError(e.args[0]) from None
    out = output_file(args.output or args.run_dir / "outputs.png")
    pages = plot_series(series, out)
    written = list(pages)
    timing_csv = sim / "step_timing.csv"
    if timing_csv.exists():
        written.append(plot_timing(load_report(sim), timing_csv, out.with_name("timing.png")))
    print("wrote " + ", ".join(str(p) for p in written))
    if len(pages) > 1:
        print(f"the outputs take {len(pages)} pages of at most {PANELS_PER_PAGE} panels; "
              "-c PARTITION/PORT (repeatable) plots chosen columns")
    return 0


def _engine_plots(args: argparse.Namespace) -> int:
    trace = load_trace(simulator_folder(args.run_dir, "outputs.csv"))
    paths = plot_engine(trace, output_dir(args.output or args.run_dir))
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0


def _check_run_folder_to_add_to(path: Path) -> None:
    """A run folder to add files to: checked to be one, and writable, before any work."""
    simulator_folder(path)
    output_dir(path)


def _mdf(args: argparse.Namespace) -> int:
    from .bus_files import BLF
    from .mdf_file import write_mdf

    _check_run_folder_to_add_to(args.run_dir)
    if args.dbc is not None and not (args.run_dir / BLF).is_file():
        # The outputs and timing are still worth the file; the user learns that the bus is not in it.
        print(f"ecu-stub: warning: --dbc {args.dbc} unused: {args.run_dir} has no {BLF} (a hilsim run folder, "
              "not a scenario folder): run.mf4 holds no bus logging", file=sys.stderr)
    print(f"wrote {write_mdf(args.run_dir, args.dbc or DBC)}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from .report_page import write_report_page

    _check_run_folder_to_add_to(args.run_dir)
    print(f"wrote {write_report_page(args.run_dir, plots=not args.no_plots)}")
    return 0


def _lcm_csv(args: argparse.Namespace) -> int:
    log = read_log(args.log)
    out = output_dir(args.output or log.path.parent / (log.path.stem + "_csv"))
    written = write_csvs(log, out)
    print(gap_report(log))
    print(f"wrote {len(written)} files to {out}")
    missing = sum(ch.missing for ch in log.channels.values())
    return 1 if args.strict and (missing or log.summary is None) else 0


def _lcm_plot(args: argparse.Namespace) -> int:
    log = read_log(args.log)
    try:
        series = [signal_series(log, name) for name in args.signal]
    except KeyError as e:
        raise UsageError(e.args[0]) from None
    written = plot_series(series, output_file(args.output or log.path.with_suffix(".png")))
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


class CanUnavailable(Exception):
    """No SocketCAN or no such interface; the message says what to do."""


def _socketcan_or_explain(what_to_do: str) -> socket.socket:
    """A raw CAN socket, or CanUnavailable saying what to do where the kernel has no SocketCAN."""
    if not hasattr(socket, "AF_CAN"):
        raise CanUnavailable("this Python has no AF_CAN support")
    try:
        return socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    except OSError as e:
        raise CanUnavailable(f"this kernel has no SocketCAN ({e.strerror}). {what_to_do}") from e


def _open_bus_or_explain(channel: str) -> None:
    """Fails early, in words, where the kernel or the interface is missing."""
    s = _socketcan_or_explain("Run it inside the guest harness, tools/vcan_guest.sh -- COMMAND, or on a Linux "
                              f"host: 'modprobe vcan && ip link add dev {channel} type vcan && ip link set up {channel}'")
    try:
        s.bind((channel,))
    except OSError as e:
        raise CanUnavailable(f"CAN interface '{channel}': {e.strerror}; create it: 'ip link add dev {channel} "
                               f"type vcan && ip link set up {channel}'") from e
    finally:
        s.close()


def _ecu(args: argparse.Namespace) -> int:
    import time

    import can

    from .control import Calibration
    from .ecu import EcuNode, TickClock, raise_to_fifo, run_on_ticks, run_periodic
    from .frames import FrameCodec

    cal = Calibration.load(args.calibration)
    codec = FrameCodec(args.dbc)
    if args.check:
        print(f"ecu-stub: ECU OK: calibration {args.calibration}, frames of {args.dbc}")
        return 0
    _open_bus_or_explain(args.channel)
    stop = [False]
    signal.signal(signal.SIGTERM, lambda *_: stop.__setitem__(0, True))
    if args.priority:
        print(f"ecu-stub: {raise_to_fifo(args.priority)}", flush=True)
    with can.Bus(interface="socketcan", channel=args.channel) as bus:
        node = EcuNode(bus, codec, cal, args.realtime_factor, lambda line: print(f"ecu-stub: {line}", flush=True),
                       lockstep=args.lockstep, warm_engine=args.warm_engine)
        end = time.monotonic() + args.duration if args.duration else float("inf")
        done = lambda: stop[0] or time.monotonic() > end  # noqa: E731
        try:
            if args.lockstep:
                ticks = TickClock(args.channel, codec)
                node.sim_clock = lambda: ticks.t_s
                print(f"ecu-stub: ECU on {args.channel}, lock-step: its task answers each HIL_Tick", flush=True)
                try:
                    run_on_ticks([node.step], ticks, done)
                finally:
                    ticks.close()
            else:
                print(f"ecu-stub: ECU on {args.channel}, task every {cal.period_s * 1e3:g} ms simulated "
                      f"(x{args.realtime_factor:g}), waiting for engine frames", flush=True)
                run_periodic([node.step], cal.period_s / args.realtime_factor, done)
        except KeyboardInterrupt:
            pass
    return 0


def _scenario(args: argparse.Namespace) -> int:
    from .frames import FrameCodec
    from .scenario import Runner, Scenario, verdict_table
    from .scenario_files import write_scenario_files

    codec = FrameCodec(args.dbc)
    scenario = Scenario.load(args.scenario, codec)
    if not args.hilsim.exists():
        raise ConfigError(f"{args.hilsim}: the simulator is not built (run tools/setup.sh)")
    out = args.out or REPO / "runs" / scenario.file.stem
    runner = Runner(scenario, codec, out, channel=args.channel, realtime_factor=args.realtime_factor,
                    hilsim=args.hilsim, with_ecu=not args.no_ecu, simulator_settings=tuple(args.sim_set),
                    priority=args.priority, emulated=args.emulated, lockstep=args.lockstep)
    runner.check()  # what the run reads, as `hilsim run --check` does, before any folder or bus
    if args.check:
        print(f"ecu-stub: scenario OK: {scenario.file} (calibration {scenario.calibration}, "
              f"simulator config {scenario.simulator_config})")
        return 0
    with output_dir_left_only_if_used(out):
        _open_bus_or_explain(args.channel)
        pace = "in lock-step" if args.lockstep else f"at x{args.realtime_factor:g}"
        print(f"ecu-stub: scenario '{scenario.name}' ({scenario.duration_s:g} s simulated {pace} "
              f"on {args.channel}, {'stub ECU' if not args.no_ecu else 'no ECU from this process'})", flush=True)
        result = runner.run()
    print((out / "sim/stdout.txt").read_text(), end="")
    if result.ecu_log:
        print("ECU log:\n" + "\n".join("  " + line for line in result.ecu_log))
    written = write_scenario_files(result, codec, out, measurement_files=not args.no_measurement_files)
    print(verdict_table(result))
    print("Scenario files: " + ", ".join(str(p) for p in written) + f"; simulator report in {out / 'sim'}")
    return 0 if result.passed else 1


def _count(n: int, thing: str) -> str:
    """'1 run', '4 runs'."""
    return f"{n} {thing}{'' if n == 1 else 's'}"


def _campaign(args: argparse.Namespace) -> int:
    if not args.hilsim.exists():
        raise ConfigError(f"{args.hilsim}: the simulator is not built (run tools/setup.sh)")
    with output_dir_left_only_if_used(args.out or REPO / "runs/campaigns" / args.campaign.stem) as out:
        return _run_campaign(args, out)


def _run_campaign(args: argparse.Namespace, out: Path) -> int:
    from .campaign import load_campaign
    from .campaign_dask import ClusterError, fan_out, finished
    from .campaign_results import plot, write_csv, write_junit
    from .frames import FrameCodec

    try:
        campaign = load_campaign(args.campaign, FrameCodec(args.dbc), out=out, hilsim=args.hilsim, dbc=args.dbc,
                                 emulated=args.emulated)
    except KeyboardInterrupt:
        print("ecu-stub: interrupted while checking the campaign; nothing ran", file=sys.stderr)
        return 130
    kept = {s.run_id: r for s in campaign.runs if (r := finished(s)) is not None}
    todo = [s for s in campaign.runs if s.run_id not in kept]
    if args.list:
        for s in campaign.runs:
            what = ", ".join(f"{k}={v}" for k, v in s.variation.items()) or "as written"
            print(f"{s.index:3d}  {s.run_id}  {'done ' if s.run_id in kept else 'to do'}  {what}")
    if not args.scheduler and not args.list:
        # The local workers make each run's vcan on this machine (campaign_run.py): fail once, here.
        _socketcan_or_explain("tools/campaign.sh runs the campaign inside the guest harness, with its Dask cluster "
                              "there; or give --scheduler of a cluster whose hosts have SocketCAN").close()
        from .campaign_run import RunError, vcan

        try:
            with vcan("hcampcheck"):
                pass
        except RunError as e:
            raise CanUnavailable(str(e)) from None
    workers = args.workers or max(1, (os.cpu_count() or 1) // campaign.runs[0].cpus_per_run)
    where = f"on the scheduler at {args.scheduler}" if args.scheduler else f"on {_count(workers, 'local Dask worker')}"
    print(f"ecu-stub: campaign '{campaign.name}': {_count(len(campaign.runs), 'run')}, {len(kept)} already done with "
          f"the same inputs, {len(todo)} to run {where}; results in {out}", flush=True)
    if args.list:
        return 0
    try:
        new, interrupted = fan_out(todo, scheduler=args.scheduler, workers=workers)
    except ClusterError as e:
        raise UsageError(str(e)) from None
    records = {**kept, **{r.run_id: r for r in new}}
    write_csv(campaign, records, out / "campaign.csv")
    write_junit(campaign, records, out / "junit.xml")
    plot(campaign, records, out / "campaign.png")
    counts = {k: sum(r.status == k for r in records.values()) for k in ("PASS", "FAIL", "ERROR")}
    print(f"ecu-stub: {counts['PASS']} passed, {counts['FAIL']} failed, {_count(counts['ERROR'], 'error')} of "
          f"{_count(len(campaign.runs), 'run')}; wrote {out / 'campaign.csv'}, {out / 'junit.xml'}, "
          f"{out / 'campaign.png'}")
    if interrupted:
        print(f"ecu-stub: interrupted: {len(records)} of {len(campaign.runs)} runs have results (kept); "
              "the same command again runs the rest", file=sys.stderr)
        return 130
    return 0 if counts["PASS"] == len(campaign.runs) else 1


def _at_least_one(text: str) -> int:
    """A count of workers: argparse names the option and exits 2 with this message."""
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of local Dask workers, at least 1, got '{text}'")
    return int(text)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ecu-stub", description=__doc__)
    p.add_argument("--version", action="version", version=f"ecu-stub {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("summary", help="print the deadline summary of a run folder")
    s.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    s.set_defaults(func=_summary)
    pl = sub.add_parser("plot", help="plot a run's outputs (and its step timing) to PNG")
    pl.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    pl.add_argument("-o", "--output", type=Path, help="PNG path (default RUN_DIR/outputs.png)")
    pl.add_argument("-c", "--column", action="append", help="column to plot (repeatable)")
    pl.set_defaults(func=_plot)
    ep = sub.add_parser("engine-plots",
                        help="plot an engine run: p over crank angle, p-V, MAP and torque over two cycles")
    ep.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    ep.add_argument("-o", "--output", type=Path, help="folder for the PNGs (default RUN_DIR)")
    ep.set_defaults(func=_engine_plots)

    md = sub.add_parser("mdf", help="write RUN_DIR/run.mf4 (ASAM MDF 4.10): outputs, step timing, wall clock "
                                     "and, in a scenario folder, the CAN bus as MDF4 bus logging")
    md.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    md.add_argument("--dbc", type=Path, help="the bus's DBC, attached to the bus logging of a scenario folder "
                                             "(default configs/engine.dbc)")
    md.set_defaults(func=_mdf)
    rp = sub.add_parser("report", help="write RUN_DIR/report.html: the run on one self-contained page")
    rp.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    rp.add_argument("--no-plots", action="store_true", help="do not draw the engine plots the folder lacks")
    rp.set_defaults(func=_report)

    lc = sub.add_parser("lcm-csv", help="an LCM log (hilsim's or lcm-logger's) to one CSV per channel, "
                                         "with its sequence gaps")
    lc.add_argument("log", type=Path, help="the log, or a run or scenario folder (its run.lcmlog)")
    lc.add_argument("-o", "--output", type=Path, help="folder for the CSVs (default LOG_csv beside the log)")
    lc.add_argument("--strict", action="store_true",
                    help="exit 1 when a record is missing or the log has no summary")
    lc.set_defaults(func=_lcm_csv)
    lp = sub.add_parser("lcm-plot", help="plot signals of an LCM log to PNG")
    lp.add_argument("log", type=Path, help="the log, or a run or scenario folder (its run.lcmlog)")
    lp.add_argument("-s", "--signal", action="append", required=True,
                    help="PARTITION/PORT, as in outputs.csv (repeatable), e.g. airpath/intake.p")
    lp.add_argument("-o", "--output", type=Path, help="PNG path (default: the log's name with .png)")
    lp.set_defaults(func=_lcm_plot)

    ecu = sub.add_parser("ecu", help="run the emulated ECU on a CAN interface until stopped")
    ecu.add_argument("--channel", default="vcan0", help="SocketCAN interface (default vcan0)")
    ecu.add_argument("--dbc", type=Path, default=DBC, help="frame contract (default configs/engine.dbc)")
    ecu.add_argument("--calibration", type=Path, default=REPO / "configs/ecu/ecu_stub.yaml",
                     help="ECU calibration (default configs/ecu/ecu_stub.yaml)")
    ecu.add_argument("--realtime-factor", type=float, default=1.0,
                     help="the simulator's real-time factor: the ECU's tasks run in simulated time")
    ecu.add_argument("--duration", type=float, default=0.0,
                     help="wall seconds to run (default: until Ctrl-C or SIGTERM)")
    ecu.add_argument("--priority", type=int, default=0, choices=range(0, 100), metavar="0-99",
                     help="SCHED_FIFO priority (0: leave SCHED_OTHER)")
    ecu.add_argument("--lockstep", action="store_true",
                     help="run the task on each HIL_Tick (a simulator in run.mode lockstep), not on the clock")
    ecu.add_argument("--warm-engine", action="store_true",
                     help="the simulator starts from a saved, settled state (run.initial_state): start the "
                          "wall-film estimate in balance, not empty")
    ecu.add_argument("--check", action="store_true",
                     help="check the calibration and the DBC and exit (no CAN interface needed)")
    ecu.set_defaults(func=_ecu)

    sc = sub.add_parser("scenario", help="run a closed-loop scenario: simulator, bench, ECU, verdict")
    sc.add_argument("scenario", type=Path, help="scenario file (configs/scenarios/*.yaml)")
    sc.add_argument("--out", type=Path, help="output folder (default runs/<scenario name>)")
    sc.add_argument("--channel", default="vcan0", help="SocketCAN interface (default vcan0)")
    sc.add_argument("--dbc", type=Path, default=DBC, help="frame contract (default configs/engine.dbc)")
    sc.add_argument("--realtime-factor", type=float, default=1.0,
                    help="slower than real time where the machine cannot keep up (a guest: 0.1)")
    sc.add_argument("--hilsim", type=Path, default=REPO / "build/hilsim", help="the simulator binary")
    sc.add_argument("--sim-set", action="append", default=[], metavar="KEY=VALUE",
                    help="passed to the simulator as --set (e.g. executive.communication_step_s=1e-4)")
    sc.add_argument("--priority", type=int, default=0, choices=range(0, 100), metavar="0-99",
                    help="SCHED_FIFO priority for the bench and ECU (0: leave SCHED_OTHER); above the "
                         "simulator's workers where they share CPUs")
    sc.add_argument("--emulated", action="store_true",
                    help="this machine is a guest (tools/vcan_guest.sh: User-Mode Linux or qemu): deadline assertions are reported, not judged")
    sc.add_argument("--no-ecu", action="store_true",
                    help="do not run the stub ECU (another controller drives the engine, or none)")
    sc.add_argument("--lockstep", action="store_true",
                    help="deterministic and as fast as the machine allows: the simulator in run.mode lockstep, "
                         "the bench and the ECU answering each HIL_Tick (--realtime-factor unused)")
    sc.add_argument("--no-measurement-files", action="store_true",
                    help="skip run.mf4 and report.html (a batch whose runs are judged by their verdicts; "
                         "`ecu-stub mdf` and `ecu-stub report` write them later)")
    sc.add_argument("--check", action="store_true",
                    help="check the scenario, its faults, its calibration and the simulator config (hilsim run "
                         "--check, with --sim-set) and exit: no folder written, no CAN interface needed")
    sc.set_defaults(func=_scenario)

    cp = sub.add_parser("campaign", help="many lock-step scenario runs over a grid of variations, on Dask: "
                                         "campaign.csv, junit.xml, campaign.png")
    cp.add_argument("campaign", type=Path, help="campaign file (configs/campaigns/*.yaml)")
    cp.add_argument("--out", type=Path, help="output folder (default runs/campaigns/<campaign file name>); "
                                             "runs already there with the same inputs are skipped")
    cp.add_argument("--workers", type=_at_least_one, metavar="N",
                    help="local Dask worker processes (default: this machine's CPUs / cpus_per_run)")
    cp.add_argument("--scheduler", metavar="ADDRESS",
                    help="an existing Dask scheduler (tcp://HOST:8786) instead of a local cluster; its workers "
                         "need this checkout at the same path, root for the vcan, and --out on a shared file system")
    cp.add_argument("--emulated", action="store_true",
                    help="the workers run in a guest (tools/vcan_guest.sh): deadline assertions reported, not judged")
    cp.add_argument("--list", action="store_true", help="print the runs (done or to do) and exit")
    cp.add_argument("--dbc", type=Path, default=DBC, help="frame contract (default configs/engine.dbc)")
    cp.add_argument("--hilsim", type=Path, default=REPO / "build/hilsim", help="the simulator binary")
    cp.set_defaults(func=_campaign)
    return p


# Every command's failures, by kind, with hilsim's exit codes (1, a failed run
# or verdict, is the commands' own return value).
EXIT_CODES: tuple[tuple[type[Exception], int], ...] = (
    (UsageError, 2), (RunFolderError, 2), (ConfigError, 2), (LcmLogError, 2),
    (OutputError, 3), (CanUnavailable, 3),
    (OSError, 3),  # anything else the machine refused (a full disk, a file it may not read)
)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)  # bad usage: argparse exits 2 itself
    try:
        code = int(args.func(args))
        sys.stdout.flush()  # a reader gone shows here, not as a message at the interpreter's exit
        return code
    except BrokenPipeError:
        # The reader (head, a pager) has what it wanted: end quietly, with the shell's status of a
        # Unix tool that SIGPIPE ended; what is still buffered goes nowhere.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE
    except tuple(kind for kind, _ in EXIT_CODES) as e:
        code = next(code for kind, code in EXIT_CODES if isinstance(e, kind))
        what = f"{e.filename}: {e.strerror}" if isinstance(e, OSError) and e.filename else str(e)
        print(f"ecu-stub: {what}", file=sys.stderr)
        return code


if __name__ == "__main__":
    sys.exit(main())
