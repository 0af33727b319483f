"""ecu-stub lcm-csv: LCM log to CSV."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import output_dir


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("lcm-csv", help="an LCM log (hilsim's or lcm-logger's) to one CSV per channel, "
                                        "with its sequence gaps")
    p.add_argument("log", type=Path, help="the log, or a run or scenario folder (its run.lcmlog)")
    p.add_argument("-o", "--output", type=Path, help="folder for the CSVs (default LOG_csv beside the log)")
    p.add_argument("--strict", action="store_true",
                   help="exit 1 when a record is missing or the log has no summary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..files.lcm_log import gap_report, read_log, write_csvs

    log = read_log(args.log)
    out = output_dir(args.output or log.path.parent / (log.path.stem + "_csv"))
    written = write_csvs(log, out)
    print(gap_report(log))
    print(f"wrote {len(written)} files to {out}")
    missing = sum(ch.missing for ch in log.channels.values())
    return 1 if args.strict and (missing or log.summary is None) else 0
