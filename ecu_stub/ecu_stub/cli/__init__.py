"""ecu-stub: command-line entry point."""

from __future__ import annotations

import argparse
import os
import signal
import sys

from .. import __version__
from ..common.errors import EcuStubError, EnvironmentFailure, UsageError
from . import campaign, ecu, engine_plots, lcm_csv, lcm_plot, mdf, plot, report, scenario, summary

# One module per command, in `--help`'s order; each imports what its command uses when it runs,
# so that `--help` and a bad argument cost no python-can, matplotlib or Dask.
COMMANDS = (summary, plot, engine_plots, mdf, report, lcm_csv, lcm_plot, ecu, scenario, campaign)

# Every command's failures, by kind, with hilsim's exit codes (1, a failed run or verdict, is the
# commands' own return value). The first kind that matches decides.
EXIT_CODES: tuple[tuple[type[Exception], int], ...] = (
    (UsageError, 2),          # a bad argument, file, folder, log, scenario, calibration or DBC
    (EnvironmentFailure, 3),  # an output path it cannot write, no SocketCAN
    (OSError, 3),             # anything else the machine refused (a full disk, a file it may not read)
)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ecu-stub", description=__doc__)
    p.add_argument("--version", action="version", version=f"ecu-stub {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add(sub)
    return p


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
    except (EcuStubError, OSError) as e:
        code = next((code for kind, code in EXIT_CODES if isinstance(e, kind)), None)
        if code is None:  # an EcuStubError of no kind: a bug here, with its traceback
            raise
        what = f"{e.filename}: {e.strerror}" if isinstance(e, OSError) and e.filename else str(e)
        print(f"ecu-stub: {what}", file=sys.stderr)
        return code


if __name__ == "__main__":
    sys.exit(main())
