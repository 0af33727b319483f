#!/usr/bin/env python3
"""Wake latency and deadlines of the hilsim executive against cyclictest, like for like.

Part 1, wake latency: cyclictest (Debian rt-tests) and hilsim at the same period, SCHED_FIFO
priority and CPU, under the same conditions: with the CPU latency request held (cyclictest's
default, hilsim's executive.cpu_latency_us: 0) and without it (cyclictest --laptop,
executive.cpu_latency_us: -1). The two tools alternate in --repeats short runs each so that the
machine's noise falls on both; the table gives the median over the repeats of each figure. hilsim
runs the smallest real model (the two lags in one worker, sleep pacing, as cyclictest sleeps;
overrun policy `skip`, as cyclictest skips the periods it missed): wake latency is taken before
any partition runs.

Part 2, deadlines: the partitioned engine (configs/engine_2500rpm.yaml, all five partitions in
one worker on --cpu, RK4, logging off, latency request held) in real time at 50 and 100 us for
each pacing mode and two overrun policies (`skip`: after a stall the next release not yet past,
as cyclictest does; `continue`, the default: the late steps run back to back, each one late and
counted): wake latency, overruns per million steps, and what cyclictest's own tail implies at
that period: the overruns its wake-ups (latency request held) would cause a worker that needs
the engine's median execution time per step, per million (implied_overruns). The polling modes need real-time
throttling off to hold a CPU for longer than kernel.sched_rt_runtime_us: --unthrottle sets it
to -1 for those runs only and restores it (root), else they run throttled and say so.

Usage: bench/wake_latency_vs_cyclictest.py [--periods-us 50,100,500,1000] [--seconds 5]
       [--repeats 3] [--engine-seconds 2] [--cpu 1] [--priority 90] [--unthrottle]
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import re
import statistics
import subprocess
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

ROOT = Path(__file__).resolve().parents[1]
RT_RUNTIME = Path("/proc/sys/kernel/sched_rt_runtime_us")
FIGURES = ("p50", "p99", "p99.9", "max")
ENGINE_PARTITIONS = "[airpath, cyl1, cyl2, cyl3, cyl4]"


def percentile_from_histogram(hist: dict[int, int], overflow_max: int, q: float) -> float:
    total = sum(hist.values())
    rank, seen = q * total, 0
    for us in sorted(hist):
        seen += hist[us]
        if seen >= rank:
            return float(us)
    return float(overflow_max)


def run_cyclictest(period_us: int, seconds: float, cpu: int, prio: int, held: bool) -> tuple[dict[str, float], dict[int, int]]:
    """The wake-latency figures [us] and the histogram (us -> count) of one run."""
    loops = int(seconds * 1e6 / period_us)
    cmd = ["cyclictest", "-t1", f"-a{cpu}", f"-p{prio}", f"-i{period_us}", f"-l{loops}", "-m", "-q", "-h20000"]
    if not held:
        cmd.append("--laptop")
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    hist: dict[int, int] = {}
    for line in out.splitlines():
        m = re.match(r"^(\d+)\s+(\d+)$", line.strip())
        if m:
            hist[int(m.group(1))] = int(m.group(2))
    max_us = int(re.search(r"# Max Latencies:\s+(\d+)", out).group(1))
    figures = {k: percentile_from_histogram(hist, max_us, q) for k, q in (("p50", 0.5), ("p99", 0.99), ("p99.9", 0.999))}
    figures["max"] = float(max_us)
    return figures, hist


def run_hilsim(config: Path, *settings: str, seconds: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [ROOT / "build/hilsim", "run", config, "--mode", "realtime", "--duration", str(seconds), "--out", tmp,
               "--set", "logging.enabled=false"]
        for s in settings:
            cmd += ["--set", s]
        subprocess.run(cmd, check=True, capture_output=True)
        return json.loads((Path(tmp) / "report.json").read_text())


def wake_figures(worker: dict) -> dict[str, float]:
    w = worker["wake_latency"]
    return {"p50": w["p50_ns"] / 1e3, "p99": w["p99_ns"] / 1e3, "p99.9": w["p999_ns"] / 1e3, "max": w["max_ns"] / 1e3}


def hilsim_lags(period_us: int, seconds: float, cpu: int, prio: int, held: bool, tmp: Path) -> dict[str, float]:
    cfg = tmp / "lags.yaml"
    cfg.write_text(
        f"model: {{name: two_lags, parameters: {ROOT / 'configs/params/two_lags.yaml'}}}\n"
        f"executive:\n  communication_step_s: {period_us * 1e-6}\n  priority: {prio}\n"
        f"  workers:\n    - {{cpu: {cpu}, partitions: [lag1, lag2]}}\n"
        f"solver: {{method: rk4, step_s: {period_us * 1e-6}}}\n"
        "inputs: {lag1.u: 1.0}\n"
    )
    # skip: after a stall, wait for the next release not yet past, as cyclictest does.
    report = run_hilsim(cfg, f"executive.cpu_latency_us={0 if held else -1}", "executive.overrun_policy=skip",
                        seconds=seconds)
    return wake_figures(report["workers"][0])


def implied_overruns(hist: dict[int, int], period_us: float, exec_us: float, policy: str) -> float:
    """The overruns that cyclictest's wake-ups would cause a worker that needs exec_us per step: a wake-up
    L late ends its step late if L + e > P. Under `skip` that is one overrun; under `continue` the late
    steps that follow run back to back and each catches up P - e, so L costs ceil(L / (P - e)) - 1."""
    slack = period_us - exec_us
    if policy == "skip":
        return sum(n for latency, n in hist.items() if latency > slack)
    return sum(n * max(0, math.ceil(latency / slack) - 1) for latency, n in hist.items())


@contextmanager
def rt_throttling_off(wanted: bool) -> Iterator[bool]:
    """Real-time throttling off for the block when wanted (and permitted); yields whether it is off."""
    before = RT_RUNTIME.read_text().strip()
    if not wanted or before == "-1":
        yield before == "-1"
        return
    try:
        RT_RUNTIME.write_text("-1\n")
    except PermissionError:
        sys.exit(f"--unthrottle writes {RT_RUNTIME}: run as root, or leave it out (the polling runs are then throttled)")
    try:
        yield True
    finally:
        RT_RUNTIME.write_text(before + "\n")


def engine(period_us: int, pacing: str, policy: str, seconds: float, cpu: int, prio: int, unthrottle: bool) -> dict:
    with rt_throttling_off(unthrottle and pacing != "sleep") as unthrottled:
        report = run_hilsim(
            ROOT / "configs/engine_2500rpm.yaml",
            f"executive.communication_step_s={period_us * 1e-6}", f"executive.priority={prio}",
            f"executive.pacing={pacing}", f"executive.overrun_policy={policy}",
            f"executive.workers=[{{cpu: {cpu}, partitions: {ENGINE_PARTITIONS}}}]", seconds=seconds)
    w = report["workers"][0]
    return {**wake_figures(w), "overruns": w["overruns"], "steps": w["execution"]["count"],
            "exec_p50": w["execution"]["p50_ns"] / 1e3, "unthrottled": unthrottled,
            "warnings": report["warnings"]}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="\n".join(__doc__.splitlines()[2:]))
    p.add_argument("--periods-us", default="50,100,500,1000", help="wake-latency periods, comma-separated (default 50,100,500,1000)")
    p.add_argument("--seconds", type=float, default=5.0, help="length of each wake-latency run (default 5)")
    p.add_argument("--repeats", type=int, default=3, help="runs of each tool and condition, alternating (default 3)")
    p.add_argument("--engine-seconds", type=float, default=2.0, help="length of each engine run, default 2 (0: skip part 2)")
    p.add_argument("--cpu", type=int, default=1, help="the CPU both tools run on (default 1)")
    p.add_argument("--priority", type=int, default=90, help="their SCHED_FIFO priority (default 90)")
    p.add_argument("--unthrottle", action="store_true",
                   help="kernel.sched_rt_runtime_us=-1 during the polling engine runs, restored after (root)")
    a = p.parse_args()
    periods = [int(x) for x in a.periods_us.split(",")]

    print(f"machine: {platform.node()}, kernel {platform.release()}, "
          f"{Path('/proc/cpuinfo').read_text().split('model name')[1].split(':')[1].splitlines()[0].strip()}; "
          f"CPU {a.cpu}, SCHED_FIFO {a.priority}, mlockall; median of {a.repeats} alternating runs of {a.seconds:g} s")
    print("\nwake latency [us]: cyclictest / hilsim (sleep pacing), ratio hilsim/cyclictest")
    print(f"{'period':>7} {'latency request':>16} " + " ".join(f"{k:>22}" for k in FIGURES))
    held_hists: dict[int, list[dict[int, int]]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for period in periods:
            for held in (True, False):
                ct, hs = [], []
                for _ in range(a.repeats):
                    figures, hist = run_cyclictest(period, a.seconds, a.cpu, a.priority, held)
                    ct.append(figures)
                    if held:
                        held_hists.setdefault(period, []).append(hist)
                    hs.append(hilsim_lags(period, a.seconds, a.cpu, a.priority, held, Path(tmp)))
                cells = []
                for k in FIGURES:
                    c, h = statistics.median(r[k] for r in ct), statistics.median(r[k] for r in hs)
                    cells.append(f"{c:7.0f} /{h:7.1f} {h / c if c else float('nan'):5.2f}")
                print(f"{period:>5}us {'held (0 us)' if held else 'none':>16} " + " ".join(f"{c:>22}" for c in cells),
                      flush=True)

    if a.engine_seconds <= 0:
        return 0
    print(f"\npartitioned engine, one worker on CPU {a.cpu}, {a.engine_seconds:g} s per run, latency request held; "
          "overruns per million steps (median of the repeats)")
    print(f"{'period':>7} {'policy':>9} {'pacing':>7} {'wake p50':>9} {'p99':>7} {'p99.9':>8} {'max':>8} "
          f"{'exec p50':>9} {'overruns/M':>11} {'cyclictest tail/M':>18}  notes")
    for period in (50, 100):
        for policy in ("skip", "continue"):
            for pacing in ("sleep", "hybrid", "spin"):
                runs = [engine(period, pacing, policy, a.engine_seconds, a.cpu, a.priority, a.unthrottle)
                        for _ in range(a.repeats)]
                med = {k: statistics.median(r[k] for r in runs) for k in (*FIGURES, "exec_p50")}
                per_m = statistics.median(1e6 * r["overruns"] / r["steps"] for r in runs)
                tail = "n/a (no cyclictest run at this period)"
                if period in held_hists:
                    shares = [1e6 * implied_overruns(h, period, med["exec_p50"], policy) / max(sum(h.values()), 1)
                              for h in held_hists[period]]
                    tail = f"{statistics.median(shares):.0f}"
                notes = "; ".join(sorted({w.split(":")[0] + ": " + w.split(": ", 2)[-1][:60] for r in runs
                                          for w in r["warnings"]}))
                if pacing != "sleep":
                    notes = ("throttling off" if runs[0]["unthrottled"] else "throttled") + (f"; {notes}" if notes else "")
                print(f"{period:>5}us {policy:>9} {pacing:>7} {med['p50']:9.1f} {med['p99']:7.1f} {med['p99.9']:8.1f} "
                      f"{med['max']:8.0f} {med['exec_p50']:9.1f} {per_m:11.0f} {tail:>18}  {notes}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
