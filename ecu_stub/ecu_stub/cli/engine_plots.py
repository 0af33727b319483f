"""ecu-stub engine-plots: engine plots of a run."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import RUN_DIR_HELP, output_dir


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("engine-plots",
                       help="plot an engine run: p over crank angle, p-V, MAP and torque over two cycles")
    p.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    p.add_argument("-o", "--output", type=Path, help="folder for the PNGs (default RUN_DIR)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..common.run_folder import RunFolderError, load_trace, simulator_folder
    from ..plots.engine import plot_engine

    sim = simulator_folder(args.run_dir, "outputs.csv")
    trace = load_trace(sim)
    try:
        paths = plot_engine(trace, output_dir(args.output or args.run_dir))
    except RunFolderError as e:  # the folder is the user's to fix: named with what it lacks
        raise RunFolderError(f"{sim}: {e}") from None
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0
