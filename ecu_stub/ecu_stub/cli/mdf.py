"""ecu-stub mdf: run.mf4."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .common import DBC, RUN_DIR_HELP, run_folder_to_add_to


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("mdf", help="write RUN_DIR/run.mf4 (ASAM MDF 4.10): outputs, step timing, wall clock "
                                    "and, in a scenario folder, the CAN bus as MDF4 bus logging")
    p.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    p.add_argument("--dbc", type=Path, help="the bus's DBC, attached to the bus logging of a scenario folder "
                                            "(default configs/engine.dbc)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..files.bus_files import BLF
    from ..files.mdf_file import write_mdf

    run_folder_to_add_to(args.run_dir)
    if args.dbc is not None and not (args.run_dir / BLF).is_file():
        # The outputs and timing are still worth the file; the user learns that the bus is not in it.
        print(f"ecu-stub: warning: --dbc {args.dbc} unused: {args.run_dir} has no {BLF} (a hilsim run folder, "
              "not a scenario folder): run.mf4 holds no bus logging", file=sys.stderr)
    print(f"wrote {write_mdf(args.run_dir, args.dbc or DBC)}")
    return 0
