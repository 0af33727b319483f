"""ecu-stub report: report.html."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import RUN_DIR_HELP, run_folder_to_add_to


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help="write RUN_DIR/report.html: the run on one self-contained page")
    p.add_argument("run_dir", type=Path, help=RUN_DIR_HELP)
    p.add_argument("--no-plots", action="store_true", help="do not draw the engine plots the folder lacks")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..report.page import write_report_page

    run_folder_to_add_to(args.run_dir)
    print(f"wrote {write_report_page(args.run_dir, plots=not args.no_plots)}")
    return 0
