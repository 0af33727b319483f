#!/usr/bin/env python3
"""What running a model as FMUs costs. First the seed paper's two lags built
in (`two_lags`) and as two Lag test FMUs (tests/fmus, FMI 2 and FMI 3), the
same partitions on one worker, the same solver and steps, as fast as
possible, logging off, alternated `--repeats` times: each variant's mean
and p99 execution per step of one partition (report.json) and the FMU's
added time per step; RK4 calls the model 4 times per step (plus the
outputs), CVODE as its statistics say. What it adds is the FMI calling
convention (set time, states and inputs, then get, per call), not physics.
Then the engine: the built-in partitioned engine (configs/engine_2500rpm.yaml)
and the same engine from its exported partition FMUs (configs/engine_fmus.yaml,
FMI 2, hilsim's own export), RK4 at 50 us, on one and on two workers: the
wall time of `--engine-seconds` simulated and the mean execution per step
of the airpath and of one cylinder. (ns per RHS call both ways:
build/bench/rhs_cost on the two configs.)

Usage: bench/fmu_overhead.py [--seconds 20] [--repeats 3] [--engine-seconds 0.6]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import tempfile
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from paper_experiments import ROOT, run  # noqa: E402

FMUS = Path(os.environ.get("HILSIM_BUILD_DIR", ROOT / "build")) / "tests/fmus"
H = 1e-4  # communication step and RK4 step, s


def model(variant: str) -> dict:
    if variant == "built-in":
        return {"name": "two_lags", "parameters": str(ROOT / "configs/params/two_lags.yaml"), "layout": "partitioned"}
    fmu = FMUS / f"fmi{variant[-1]}/Lag.fmu"
    if not fmu.exists():
        raise SystemExit(f"{fmu} is not built (cmake --build build: target hilsim_test_fmus)")
    lag = {"fmu": str(fmu), "parameters": {"tau": 0.5, "y0": 0.0}}
    return {"name": "system", "components": [{"name": "lag1", **lag}, {"name": "lag2", **lag}],
            "connections": [["lag1.y", "lag2.u"]]}


def config(variant: str, solver: dict, seconds: float) -> dict:
    return {
        "run": {"duration_s": seconds, "mode": "afap"},
        "model": model(variant),
        "executive": {"communication_step_s": H, "workers": [{"cpu": 1, "partitions": ["lag1", "lag2"]}]},
        "solver": solver,
        "trace": {"start_s": seconds},
        "logging": {"enabled": False},
        "inputs": {"lag1.u": 1.0},
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\nUsage:")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per run")
    ap.add_argument("--repeats", type=int, default=3, help="runs of each variant, alternated")
    ap.add_argument("--engine-seconds", type=float, default=0.6, help="simulated seconds per engine run")
    args = ap.parse_args()
    print(f"machine: {platform.node()}, {platform.processor() or platform.machine()}, kernel {platform.release()}; "
          f"two lags, 2 partitions on 1 worker (CPU 1), step {H * 1e6:g} us, {args.seconds:g} s per run, "
          f"median of {args.repeats}")
    variants = ["built-in", "FMI 2", "FMI 3"]
    solvers = {"rk4": {"method": "rk4", "step_s": H}, "cvode_bdf": {"method": "cvode_bdf", "step_s": H}}
    print(f"  {'solver':<10} {'variant':<9} {'lag2 exec mean':>15} {'p99':>8} {'RHS/step':>9} {'added/step':>11}")
    with tempfile.TemporaryDirectory() as tmp:
        for solver_name, solver in solvers.items():
            samples: dict[str, list[tuple[float, float, float]]] = {v: [] for v in variants}
            for r in range(args.repeats):
                for v in variants:
                    rep = run(config(v, solver, args.seconds), Path(tmp), f"{solver_name}_{v[-1]}_{r}").report
                    p = next(p for p in rep["partitions"] if p["name"] == "lag2")
                    steps = rep["steps_done"]
                    samples[v].append((p["execution"]["mean_ns"] / 1e3, p["execution"]["p99_ns"] / 1e3,
                                       p["solver_stats"]["rhs_evaluations"] / steps))
            base = statistics.median(s[0] for s in samples["built-in"])
            for v in variants:
                mean = statistics.median(s[0] for s in samples[v])
                p99 = statistics.median(s[1] for s in samples[v])
                rhs = statistics.median(s[2] for s in samples[v])
                added = "" if v == "built-in" else f"{mean - base:+.2f} us"
                print(f"  {solver_name:<10} {v:<9} {mean:>12.2f} us {p99:>5.2f} us {rhs:>9.2f} {added:>11}")
        engine(args, Path(tmp))
    return 0


def engine(args: argparse.Namespace, tmp: Path) -> None:
    configs = {"built-in": ROOT / "configs/engine_2500rpm.yaml", "FMUs": ROOT / "configs/engine_fmus.yaml"}
    layouts = {"1 worker": [{"cpu": 1, "partitions": ["airpath", "cyl1", "cyl2", "cyl3", "cyl4"]}],
               "2 workers": [{"cpu": 0, "partitions": ["airpath", "cyl1"]},
                             {"cpu": 1, "partitions": ["cyl2", "cyl3", "cyl4"]}]}
    print(f"\nthe engine, partitioned, RK4 50 us, {args.engine_seconds:g} s simulated, median of {args.repeats}")
    print(f"  {'layout':<10} {'model':<9} {'wall':>8} {'airpath exec':>13} {'cyl1 exec':>10}")
    for layout, workers in layouts.items():
        samples: dict[str, list[tuple[float, float, float]]] = {v: [] for v in configs}
        for r in range(args.repeats):
            for v, path in configs.items():
                config = yaml.safe_load(path.read_text())
                for c in config["model"].get("components", []):  # the config's paths, from another folder
                    c["fmu"] = str((path.parent / c["fmu"]).resolve())
                if "parameters" in config["model"]:
                    config["model"]["parameters"] = str((path.parent / config["model"]["parameters"]).resolve())
                config["run"]["duration_s"] = args.engine_seconds
                config["executive"]["workers"] = workers
                config["logging"] = {"enabled": False}
                config["trace"] = {"start_s": args.engine_seconds}
                rep = run(config, tmp, f"engine_{layout[0]}_{v}_{r}").report
                parts = {p["name"]: p["execution"]["mean_ns"] / 1e3 for p in rep["partitions"]}
                samples[v].append((rep["wall_time_s"], parts["airpath"], parts["cyl1"]))
        for v in configs:
            wall, air, cyl = (statistics.median(s[i] for s in samples[v]) for i in range(3))
            print(f"  {layout:<10} {v:<9} {wall:>6.3f} s {air:>10.2f} us {cyl:>7.2f} us")

if __name__ == "__main__":
    sys.exit(main())
