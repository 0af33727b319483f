"""ecu-stub plot: plot a run's outputs (and its step timing) to PNG."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import RUN_DIR_HELP, output_file


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plot", help="plot a run's outputs (and its step timing) to PNG")
    p.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    p.add_argument("-o", "--output", type=Path, help="PNG path (default RUN_DIR/outputs.png)")
    p.add_argument("-c", "--column", action="append", help="column to plot (repeatable)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..common.errors import UsageError
    from ..common.run_folder import load_report, load_trace, simulator_folder
    from ..plots.series import PANELS_PER_PAGE, plot_series, plot_timing, trace_series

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
