#!/usr/bin/env python3
"""Wake latency of the hilsim executive against cyclictest, same machine, same run.

Runs cyclictest (Debian rt-tests) and hilsim at the same period, SCHED_FIFO
priority and CPU, alternating in --repeats short runs each so that the machine's
noise falls on both, and prints the median over the repeats of each
wake-latency figure (p50, p99, p99.9, max) side by side with their ratios. The executive runs the smallest real
model (the two lags in one worker): wake latency is taken before any partition
runs, so the model's few microseconds of work do not enter it.

Usage: bench/wake_latency_vs_cyclictest.py [--period-us 500] [--seconds 10] [--repeats 4] [--cpu 1] [--priority 90]
"""

from __future__ import annotations

import argparse
import json
import statistics
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def percentile_from_histogram(hist: dict[int, int], overflow_max: int, q: float) -> float:
    total = sum(hist.values())
    rank, seen = q * total, 0
    for us in sorted(hist):
        seen += hist[us]
        if seen >= rank:
            return float(us)
    return float(overflow_max)


def run_cyclictest(period_us: int, seconds: float, cpu: int, prio: int) -> dict[str, float]:
    loops = int(seconds * 1e6 / period_us)
    out = subprocess.run(
        ["cyclictest", "-t1", f"-a{cpu}", f"-p{prio}", f"-i{period_us}", f"-l{loops}", "-m", "-q", "-h20000"],
        capture_output=True, text=True, check=True,
    ).stdout
    hist: dict[int, int] = {}
    for line in out.splitlines():
        m = re.match(r"^(\d+)\s+(\d+)$", line.strip())
        if m:
            hist[int(m.group(1))] = int(m.group(2))
    max_us = int(re.search(r"# Max Latencies:\s+(\d+)", out).group(1))
    return {
        "p50": percentile_from_histogram(hist, max_us, 0.5),
        "p99": percentile_from_histogram(hist, max_us, 0.99),
        "p99.9": percentile_from_histogram(hist, max_us, 0.999),
        "max": float(max_us),
    }


def run_hilsim(period_us: int, seconds: float, cpu: int, prio: int) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "bench.yaml"
        cfg.write_text(
            f"run: {{duration_s: {seconds}, mode: realtime}}\n"
            f"model: {{name: two_lags, parameters: {ROOT / 'configs/params/two_lags.yaml'}}}\n"
            f"executive:\n  communication_step_s: {period_us * 1e-6}\n  priority: {prio}\n"
            f"  workers:\n    - {{cpu: {cpu}, partitions: [lag1, lag2]}}\n"
            f"solver: {{method: rk4, step_s: {period_us * 1e-6}}}\n"
            "inputs: {lag1.u: 1.0}\n"
        )
        subprocess.run([ROOT / "build/hilsim", "run", cfg, "--out", tmp], check=True, capture_output=True)
        w = json.loads((Path(tmp) / "report.json").read_text())["workers"][0]["wake_latency"]
        return {"p50": w["p50_ns"] / 1e3, "p99": w["p99_ns"] / 1e3, "p99.9": w["p999_ns"] / 1e3,
                "max": w["max_ns"] / 1e3}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--period-us", type=int, default=500)
    p.add_argument("--seconds", type=float, default=10.0, help="length of each run")
    p.add_argument("--repeats", type=int, default=4, help="runs of each tool, alternating")
    p.add_argument("--cpu", type=int, default=1)
    p.add_argument("--priority", type=int, default=90)
    a = p.parse_args()
    runs: dict[str, list[dict[str, float]]] = {"cyclictest": [], "hilsim": []}
    for _ in range(a.repeats):
        runs["cyclictest"].append(run_cyclictest(a.period_us, a.seconds, a.cpu, a.priority))
        runs["hilsim"].append(run_hilsim(a.period_us, a.seconds, a.cpu, a.priority))
    kernel = subprocess.run(["uname", "-r"], capture_output=True, text=True).stdout.strip()
    print(f"wake latency [us], period {a.period_us} us, {a.repeats} x {a.seconds:g} s per tool (alternating), "
          f"CPU {a.cpu}, SCHED_FIFO {a.priority}, kernel {kernel}; median over the repeats")
    print(f"{'':12}{'cyclictest':>12}{'hilsim':>12}{'ratio':>8}   per-run hilsim/cyclictest")
    for k in ("p50", "p99", "p99.9", "max"):
        ct = statistics.median(r[k] for r in runs["cyclictest"])
        hs = statistics.median(r[k] for r in runs["hilsim"])
        ratio = hs / ct if ct else float("nan")
        each = " ".join(f"{h[k]:.0f}/{c[k]:.0f}" for h, c in zip(runs["hilsim"], runs["cyclictest"]))
        print(f"{k:12}{ct:12.1f}{hs:12.1f}{ratio:8.2f}   {each}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
