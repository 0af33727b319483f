#!/usr/bin/env python3
"""What the LCM log costs the workers: the partitioned engine (2 workers,
RK4 at 50 us) with logging off and on (every step, every channel, file
provider), alternated `--repeats` times. Prints each worker's mean and p99
execution time per step from report.json and the added mean in percent
(goal: under 5 %), in real time (default rings; the logger thread runs
beside the workers) and as fast as possible (the workers on every CPU, the
logger drains at the end: rings for the whole run, only the push cost).

Usage: bench/logging_overhead.py [--seconds 5] [--repeats 3]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from paper_experiments import engine_config, run  # noqa: E402


def worker_execution(report: dict) -> list[tuple[float, float]]:
    """(mean, p99) execution time per step of each worker, us."""
    return [(w["execution"]["mean_ns"] / 1e3, w["execution"]["p99_ns"] / 1e3) for w in report["workers"]]


def main() -> int:
    # The whole description as written; argparse prints the usage itself.
    ap = argparse.ArgumentParser(description=__doc__.split("\n\nUsage:")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per run")
    ap.add_argument("--repeats", type=int, default=3, help="runs with logging off and on each, alternated")
    args = ap.parse_args()
    workers = [{"cpu": 0, "partitions": ["airpath", "cyl1"]}, {"cpu": 1, "partitions": ["cyl2", "cyl3", "cyl4"]}]
    print(f"machine: {platform.node()}, {platform.processor() or platform.machine()}, "
          f"kernel {platform.release()}; engine partitioned, 2 workers, RK4 50 us, {args.seconds:g} s per run, "
          f"{args.repeats} runs each, alternated")
    with tempfile.TemporaryDirectory() as tmp:
        for mode in ("realtime", "afap"):
            figures: dict[bool, list[list[tuple[float, float]]]] = {False: [], True: []}
            drops = 0
            for i in range(args.repeats):
                for logging in (False, True):
                    cfg = engine_config(workers=workers, duration=args.seconds, mode=mode)
                    cfg["logging"] = {"enabled": logging}
                    if mode == "afap":  # the logger drains only at the end: rings for the whole run
                        cfg["logging"]["ring_capacity"] = int(args.seconds / 50e-6) + 1
                    r = run(cfg, Path(tmp), f"{mode}_{logging}_{i}").report
                    figures[logging].append(worker_execution(r))
                    if logging:
                        drops += r["logging"]["dropped"]
            print(f"\n{mode}: execution per step [us], median over runs (logging dropped {drops} records)")
            print(f"  {'worker':<8}{'mean off':>10}{'mean on':>10}{'added':>9}{'p99 off':>10}{'p99 on':>10}")
            for w in range(len(workers)):
                off_mean = statistics.median(f[w][0] for f in figures[False])
                on_mean = statistics.median(f[w][0] for f in figures[True])
                off_p99 = statistics.median(f[w][1] for f in figures[False])
                on_p99 = statistics.median(f[w][1] for f in figures[True])
                print(f"  {w:<8}{off_mean:>10.2f}{on_mean:>10.2f}{(on_mean / off_mean - 1) * 100:>8.1f}%"
                      f"{off_p99:>10.2f}{on_p99:>10.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
