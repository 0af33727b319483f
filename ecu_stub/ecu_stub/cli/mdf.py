"""ecu-stub mdf: run.mf4."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .common import DBC, RUN_DIR_HELP, run_folder_to_add_to


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("mdf", help="write RUN_DIR/run.mf4 (ASAM MDF 4.10): outputs, step timing, wall clock "
                                    "and the CAN bus as MDF4 bus logging (a scenario's bus.blf, or the frames "
                                    "a hilsim run with CAN logged)")
    p.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    p.add_argument("--dbc", type=Path, help="the bus's DBC, attached to the bus logging "
                                            "(default configs/engine.dbc)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..files.mdf_file import bus_source, write_mdf

    run_folder_to_add_to(args.run_dir)
    if args.dbc is not None and bus_source(args.run_dir) is None:
        # The outputs and timing are still worth the file; the user learns that the bus is not in it.
        print(f"ecu-stub: warning: --dbc {args.dbc} unused: {args.run_dir} has neither a bus.blf (a scenario "
              "folder's) nor CAN frames in its LCM log (a hilsim run with can.enabled and logging): run.mf4 holds "
              "no bus logging", file=sys.stderr)
    print(f"wrote {write_mdf(args.run_dir, args.dbc or DBC)}")
    return 0
