"""ecu-stub summary: the deadline summary of a run folder."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import RUN_DIR_HELP


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("summary", help="print the deadline summary of a run folder")
    p.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..common.run_folder import load_report, simulator_folder
    from ..report.summary import deadline_table

    print(deadline_table(load_report(simulator_folder(args.run_dir))))
    return 0
