"""ecu-stub: command-line entry point."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import __version__
from .engine_plots import plot_engine
from .plotting import plot_outputs, plot_timing
from .run_folder import RunFolderError, load_report, load_trace
from .summary import deadline_table


def _summary(args: argparse.Namespace) -> int:
    print(deadline_table(load_report(args.run_dir)))
    return 0


def _plot(args: argparse.Namespace) -> int:
    out = args.output or args.run_dir / "outputs.png"
    trace = load_trace(args.run_dir)
    try:
        plot_outputs(trace, out, args.column or None)
    except KeyError as e:
        print(f"ecu-stub: {e.args[0]}", file=sys.stderr)
        return 2
    timing_csv = args.run_dir / "step_timing.csv"
    if timing_csv.exists():
        timing_png = out.with_name("timing.png")
        plot_timing(load_report(args.run_dir), timing_csv, timing_png)
        print(f"wrote {out}, {timing_png}")
    else:
        print(f"wrote {out}")
    return 0


def _engine_plots(args: argparse.Namespace) -> int:
    out_dir = args.output or args.run_dir
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = plot_engine(load_trace(args.run_dir), out_dir)
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ecu-stub", description=__doc__)
    p.add_argument("--version", action="version", version=f"ecu-stub {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("summary", help="print the deadline summary of a run folder")
    s.add_argument("run_dir", type=Path)
    s.set_defaults(func=_summary)
    pl = sub.add_parser("plot", help="plot a run's outputs (and its step timing) to PNG")
    pl.add_argument("run_dir", type=Path)
    pl.add_argument("-o", "--output", type=Path, help="PNG path (default RUN_DIR/outputs.png)")
    pl.add_argument("-c", "--column", action="append", help="column to plot (repeatable)")
    pl.set_defaults(func=_plot)
    ep = sub.add_parser("engine-plots",
                        help="plot an engine run: p over crank angle, p-V, MAP and torque over two cycles")
    ep.add_argument("run_dir", type=Path)
    ep.add_argument("-o", "--output", type=Path, help="folder for the PNGs (default RUN_DIR)")
    ep.set_defaults(func=_engine_plots)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except RunFolderError as e:
        print(f"ecu-stub: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
