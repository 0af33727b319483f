"""ecu-stub lcm-plot: LCM log plots."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import output_file


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("lcm-plot", help="plot signals of an LCM log to PNG")
    p.add_argument("log", type=Path, help="the log, or a run or scenario folder (its run.lcmlog)")
    p.add_argument("-s", "--signal", action="append", required=True,
                   help="PARTITION/PORT, as in outputs.csv (repeatable), e.g. airpath/intake.p")
    p.add_argument("-o", "--output", type=Path, help="PNG path (default: the log's name with .png)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..common.errors import UsageError
    from ..files.lcm_log import read_log, signal_series
    from ..plots.series import plot_series

    log = read_log(args.log)
    try:
        series = [signal_series(log, name) for name in args.signal]
    except KeyError as e:
        raise UsageError(e.args[0]) from None
    written = plot_series(series, output_file(args.output or log.path.with_suffix(".png")))
    print("wrote " + ", ".join(str(p) for p in written))
    return 0
