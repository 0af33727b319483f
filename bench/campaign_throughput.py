#!/usr/bin/env python3
"""Campaign throughput: the same campaign of --runs lock-step runs of one
scenario (a grid over the ECU's spark offset) on a LocalCluster of 1 and of 2
workers, each into a fresh folder: the runs per minute over the whole
command (Dask's start and the imports of its workers included) and the
mean wall time of one run as its worker measured it. The runs pass, so none
plots (run_plots: failed). Without SocketCAN here, it runs
itself inside the qemu guest (tools/vcan_guest.sh --guest qemu: two workers
need two CPUs, and User-Mode Linux has one), where TCG sets the pace: figures
from there say what the guest does, not what a host would.

Usage: bench/campaign_throughput.py [--runs 4] [--scenario tests/guest/campaign/part_load_short.yaml] [--workers 1,2]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ECU_STUB = ROOT / ".venv/bin/ecu-stub"


def has_socketcan() -> bool:
    try:
        socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
        return True
    except (OSError, AttributeError):
        return False


def campaign_file(folder: Path, scenario: Path, runs: int) -> Path:
    path = folder / "throughput.yaml"
    offsets = ", ".join(f"{0.5 * i:.1f}" for i in range(runs))
    path.write_text(f"name: throughput\nscenarios: [{scenario.resolve()}]\ngrid:\n  ecu.spark.offset_deg: [{offsets}]\n")
    return path


def measure(campaign: Path, workers: int, out: Path, emulated: bool) -> dict:
    start = time.monotonic()
    r = subprocess.run([str(ECU_STUB), "campaign", str(campaign), "--workers", str(workers), "--out", str(out),
                        *(["--emulated"] if emulated else [])], capture_output=True, text=True)
    wall = time.monotonic() - start
    with (out / "campaign.csv").open() as f:
        rows = list(csv.DictReader(f))
    if r.returncode not in (0, 1) or any(row["verdict"] == "ERROR" for row in rows):
        raise SystemExit(f"the campaign on {workers} workers broke:\n{r.stdout}\n{r.stderr}")
    run_walls = [float(row["wall_s"]) for row in rows]
    return {"workers": workers, "runs": len(rows), "wall_s": wall, "run_wall_s": run_walls,
            "verdicts": [row["verdict"] for row in rows]}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=4)
    p.add_argument("--scenario", type=Path, default=ROOT / "tests/guest/campaign/part_load_short.yaml",
                   help="default: the campaign tests' 1 s at part load")
    p.add_argument("--workers", default="1,2")
    p.add_argument("--in-guest", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if not has_socketcan():
        if args.in_guest:
            raise SystemExit("no SocketCAN inside the guest either")
        print("campaign_throughput: no SocketCAN here: running inside the qemu guest (TCG)", flush=True)
        cmd = [str(ROOT / "tools/vcan_guest.sh"), "--guest", "qemu", "--timeout", "3600", "--", str(ROOT / ".venv/bin/python"),
               str(Path(__file__).resolve()), "--in-guest", "--runs", str(args.runs), "--scenario",
               str(args.scenario.resolve()), "--workers", args.workers]
        return subprocess.run(cmd).returncode
    where = ("the qemu guest (TCG, 2 vCPUs) on " if args.in_guest else "") + \
        f"{platform.node()}: {os.cpu_count()} CPUs, {platform.release()}"
    print(f"Machine: {where}")
    print(f"Campaign: {args.runs} lock-step runs of {args.scenario.relative_to(ROOT)} (a grid over ecu.spark.offset_deg)")
    results = []
    with tempfile.TemporaryDirectory(dir=ROOT / "build") as tmp:
        campaign = campaign_file(Path(tmp), args.scenario, args.runs)
        for n in (int(w) for w in args.workers.split(",")):
            results.append(measure(campaign, n, Path(tmp) / f"w{n}", args.in_guest))
    print("\n| workers | runs | campaign wall (s) | runs per minute | mean run wall (s) | verdicts |")
    print("|---|---|---|---|---|---|")
    for r in results:
        print(f"| {r['workers']} | {r['runs']} | {r['wall_s']:.1f} | {r['runs'] / r['wall_s'] * 60:.2f} | "
              f"{sum(r['run_wall_s']) / len(r['run_wall_s']):.1f} | {', '.join(sorted(set(r['verdicts'])))} |")
    print(json.dumps(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
