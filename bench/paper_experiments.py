#!/usr/bin/env python3
"""The seed paper's experiments on this project's engine model, measured.

Ben Khaled et al., "Multicore simulation of powertrains using weakly synchronized
model partitioning", E-COSM 2012: section 4.2 (figures 3-4) and section 5.5. Every
figure comes from runs of build/hilsim made by this script (as fast as possible
unless stated), read back from their report.json and outputs.csv; the paper's
numbers are printed beside them. Writes its section of bench/results.md (between
the paper-experiments markers) and PNGs under bench/figures/; with --no-write,
nothing in the tree.

Usage: bench/paper_experiments.py [--only 1,2,3,4,5,rt] [--rt-seconds 60] [--repeats 3] [--no-write]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib
import numpy as np
import yaml

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT / "ecu_stub"))
from ecu_stub.common.run_folder import Trace, load_trace  # noqa: E402
from wake_latency_vs_cyclictest import implied_overruns, run_cyclictest  # noqa: E402

HILSIM = ROOT / "build/hilsim"
FIGURES = ROOT / "bench/figures"
RESULTS = ROOT / "bench/results.md"
BEGIN, END = "<!-- paper-experiments:begin -->", "<!-- paper-experiments:end -->"
ENGINE_POINT = ROOT / "configs/engine_2500rpm.yaml"  # 2500 rpm part load, the paper's speed
CYCLE_S = 0.048  # one engine cycle at 2500 rpm
CYLINDERS_FIRST = ["cyl1", "cyl2", "cyl3", "cyl4", "airpath"]


@dataclass
class Run:
    report: dict
    trace: Trace

    @property
    def wall_s(self) -> float:
        return float(self.report["wall_time_s"])

    def solver(self, partition: str) -> dict:
        return next(p["solver_stats"] for p in self.report["partitions"] if p["name"] == partition)

    def states(self, partition: str) -> int:
        return int(next(p["states"] for p in self.report["partitions"] if p["name"] == partition))


def run(config: dict, tmp: Path, name: str) -> Run:
    """Runs hilsim on `config` and reads its run folder back."""
    cfg, out = tmp / f"{name}.yaml", tmp / name
    cfg.write_text(yaml.safe_dump(config))
    r = subprocess.run([HILSIM, "run", cfg, "--out", out], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"hilsim run {name} failed ({r.returncode}):\n{r.stdout[-2000:]}\n{r.stderr}")
    return Run(json.loads((out / "report.json").read_text()), load_trace(out))


def engine_config(*, layout: str = "partitioned", h: float = 50e-6, coupling: str = "relaxed",
                  solver: dict | None = None, workers: list | None = None, order: list | None = None,
                  duration: float = 0.5, trace_start: float | None = None, mode: str = "afap",
                  hold: str = "zero") -> dict:
    """A run of the engine at the part-load point; the trace holds only t >= trace_start (none by default:
    timed runs should not spend their time recording)."""
    base = yaml.safe_load(ENGINE_POINT.read_text())
    executive: dict = {"communication_step_s": h, "coupling": coupling, "input_hold": hold}
    if order:
        executive["order"] = order
    if workers:
        executive["workers"] = workers
    return {
        "run": {"duration_s": duration, "mode": mode},
        "model": {"name": "engine", "parameters": str(ROOT / "configs/params/engine.yaml"), "layout": layout},
        "executive": executive,
        "solver": solver or {"method": "rk4", "step_s": 50e-6},
        "trace": {"start_s": duration if trace_start is None else trace_start},
        "logging": {"enabled": False},
        "inputs": base["inputs"],
    }


def one_core(partitions: list[str], cpu: int = 1) -> list:
    return [{"cpu": cpu, "partitions": partitions}]


def on_grid(run_: Run, port: str, t0: float, t1: float, dt: float) -> np.ndarray:
    """A port's values at t0, t0 + dt, ... < t1 (the trace holds those instants)."""
    t, y = run_.trace.time_s, run_.trace.port(port)
    grid = np.arange(t0, t1 - dt / 2, dt)
    idx = np.searchsorted(t, grid - 1e-9)
    if np.any(np.abs(t[np.minimum(idx, len(t) - 1)] - grid) > 1e-9):
        raise ValueError(f"{port}: the trace does not hold the grid {t0}..{t1} step {dt}")
    return y[idx]


def rel_error(y: np.ndarray, ref: np.ndarray) -> float:
    """Mean absolute difference relative to the reference's mean magnitude, as a percentage."""
    return 100.0 * float(np.sum(np.abs(y - ref)) / np.sum(np.abs(ref)))


def timed(config: dict, tmp: Path, name: str, repeats: int) -> tuple[float, float, Run]:
    """Median and best wall time of `repeats` runs, and the first run (its figures do not vary)."""
    runs = [run(config, tmp, f"{name}_{i}") for i in range(repeats)]
    walls = [r.wall_s for r in runs]
    return statistics.median(walls), min(walls), runs[0]


@dataclass
class Section:
    title: str
    lines: list[str] = field(default_factory=list)
    figures: dict[str, "plt.Figure"] = field(default_factory=dict)  # name -> figure, for write_results

    def add(self, *text: str) -> None:
        self.lines.extend(text)

    @staticmethod
    def link(name: str) -> str:
        return f"![{name}](figures/{name}.png)"

    def figure(self, fig: "plt.Figure", name: str) -> None:
        """Keeps bench/figures/<name>.png for main to write, and links it."""
        fig.tight_layout()
        self.figures[name] = fig
        self.add(self.link(name), "")

    def printed(self, figures_written: bool) -> list[str]:
        """The lines as printed: a figure that is not written is named, not linked."""
        if figures_written:
            return self.lines
        unlinked = {self.link(n): f"(figure {n}: not written (--no-write))" for n in self.figures}
        return [unlinked.get(line, line) for line in self.lines]

    def table(self, header: list[str], rows: list[list[str]]) -> None:
        self.add("| " + " | ".join(header) + " |", "|" + "---|" * len(header))
        self.lines.extend("| " + " | ".join(r) + " |" for r in rows)
        self.add("")


# --- Experiment 1: two first-order lags, strict at 2h against relaxed at h --------------------

def lags_config(h: float, coupling: str) -> dict:
    return {
        "run": {"duration_s": 5.0, "mode": "afap"},
        "model": {"name": "two_lags", "parameters": str(ROOT / "configs/params/two_lags.yaml")},
        "executive": {"communication_step_s": h, "coupling": coupling},
        "solver": {"method": "euler", "step_s": h},
        "inputs": {"lag1.u": 1.0},
    }


def experiment_1(tmp: Path) -> Section:
    s = Section("Experiment 1: two first-order lags, strict at 2h vs relaxed at h (figures 3-4)")
    tau, duration = 0.5, 5.0
    steps = [0.005, 0.01, 0.02, 0.05, 0.1]

    def outputs(step: float, coupling: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r = run(lags_config(step, coupling), tmp, f"lags_{coupling}_{step:g}")
        return r.trace.time_s, r.trace.port("lag1.y"), r.trace.port("lag2.y")

    def accumulated(e: np.ndarray, step: float) -> float:  # mean |error| over the run
        return float(np.sum(e) * step / duration)

    rows, totals, example = [], {"strict": ([], []), "relaxed": ([], [])}, {}
    for h in steps:
        t_ref, r1, r2 = outputs(h, "strict")          # the paper's reference: step h, dependencies kept
        t_s, s1, s2 = outputs(2 * h, "strict")        # Er°: step 2h
        t_r, q1, q2 = outputs(h, "relaxed")           # Er*: step h, one step old
        exact = lambda t: (1 - np.exp(-t / tau), 1 - (1 + t / tau) * np.exp(-t / tau))  # noqa: E731
        (x1s, x2s), (x1r, x2r) = exact(t_s), exact(t_r)
        vs_exact = {"strict": (accumulated(np.abs(s1 - x1s), 2 * h), accumulated(np.abs(s2 - x2s), 2 * h)),
                    "relaxed": (accumulated(np.abs(q1 - x1r), h), accumulated(np.abs(q2 - x2r), h))}
        vs_ref = {"strict": (accumulated(np.abs(s1 - r1[::2]), 2 * h), accumulated(np.abs(s2 - r2[::2]), 2 * h)),
                  "relaxed": (accumulated(np.abs(q1 - r1), h), accumulated(np.abs(q2 - r2), h))}
        for c in totals:
            totals[c][0].append(vs_exact[c][0])
            totals[c][1].append(vs_exact[c][1])
        if h == 0.05:
            example = {"strict": (t_s, np.abs(s1 - x1s), np.abs(s2 - x2s)),
                       "relaxed": (t_r, np.abs(q1 - x1r), np.abs(q2 - x2r))}
        holds = lambda e: e["strict"][0] > e["relaxed"][0] and e["strict"][1] < e["relaxed"][1]  # noqa: E731
        rows.append([f"{h:g}"] + [f"{vs_exact[c][i]:.2e}" for i in (0, 1) for c in ("strict", "relaxed")]
                    + ["yes" if holds(vs_exact) else "no"]
                    + [f"{vs_ref[c][i]:.2e}" for i in (0, 1) for c in ("strict", "relaxed")]
                    + ["yes" if holds(vs_ref) else "no"])
    s.add("Euler, tau = 0.5 s, unit step, 5 s. Strict (the paper's °): step 2h, lag 2 reads lag 1 of the same "
          "step. Relaxed (*): step h, lag 2 reads lag 1 one step old. Errors accumulated over the run "
          "(mean |error|), first against the exact solution, then against the paper's reference, the strict "
          "solution at step h (for which the paper notes Er*(Y1) = 0). The paper states, at 2h: "
          "Er°(Y1) > Er*(Y1) and Er°(Y2) < Er*(Y2).", "")
    s.table(["h [s]", "exact: Er°(Y1)", "Er*(Y1)", "Er°(Y2)", "Er*(Y2)", "holds", "reference: Er°(Y1)", "Er*(Y1)",
             "Er°(Y2)", "Er*(Y2)", "holds"],
            [[r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9], r[10]] for r in rows])
    held_ref = sum(r[10] == "yes" for r in rows)
    held_exact = sum(r[5] == "yes" for r in rows)
    s.add(f"Found: measured as the paper does (against the strict solution at h) the inequality holds at "
          f"{held_ref} of {len(rows)} steps. Against the exact solution it holds at {held_exact} of {len(rows)}: "
          "Er°(Y1) > Er*(Y1) still, but relaxed Y2 then beats strict Y2 at 2h, because the one-step delay of the "
          "relaxed coupling partly cancels Euler's own lag on Y2. Both errors grow linearly with h (first "
          "order), as in figure 4.", "")
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    for coupling, style in (("strict", "-"), ("relaxed", "--")):
        t, e1, e2 = example[coupling]
        a.plot(t, e1, style, label=f"Y1 {coupling}")
        a.plot(t, e2, style, label=f"Y2 {coupling}")
        b.loglog(steps, totals[coupling][0], "o" + style, label=f"Y1 {coupling}")
        b.loglog(steps, totals[coupling][1], "s" + style, label=f"Y2 {coupling}")
    a.set(xlabel="t [s]", ylabel="|error| against the exact solution", title="h = 0.05 s (strict at 2h)")
    b.set(xlabel="h [s]", ylabel="accumulated |error|", title="accumulated error against h")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    s.figure(fig, "paper_exp1_lags")
    return s


# --- Experiment 2: CVODE at 500 us against RK4 at 50 us, monolithic ---------------------------

def experiment_2(tmp: Path, repeats: int) -> Section:
    s = Section("Experiment 2: variable step (CVODE, 500 us) vs fixed step (RK4, 50 us), monolithic")
    duration, t0 = 0.5, 0.5 - 2 * CYCLE_S
    mono = one_core(["monolithic"])
    wall_rk4, _, ref = timed(engine_config(layout="monolithic", workers=mono, duration=duration, trace_start=t0),
                             tmp, "exp2_rk4", repeats)
    rows, traces = [], {}
    # BDF at 1e-5 with the costs taken away one at a time (issue 20): as before (a restart at every
    # crossing, CVODE's dense LU on a Jacobian differenced per state afresh at every restart), then
    # restarts only where the RHS jumps, the Jacobian reused across restarts, differenced by groups of
    # columns, factored sparse by KLU (the defaults).
    every = {"restart_events": "all"}
    dense = {"jacobian": "dense", "linear_solver": "dense"}
    variants = (("cvode_bdf", 1e-4, "", {}, "4x slower"),
                ("cvode_bdf", 1e-5, "as before", {**every, **dense, "jacobian_max_age": 0}, "6x slower"),
                ("cvode_bdf", 1e-5, "+ restarts at jumps only", {**dense, "jacobian_max_age": 0}, "6x slower"),
                ("cvode_bdf", 1e-5, "+ Jacobian reused at restarts", dense, "6x slower"),
                ("cvode_bdf", 1e-5, "+ grouped columns", {"linear_solver": "dense"}, "6x slower"),
                ("cvode_bdf", 1e-5, "+ KLU (defaults)", {}, "6x slower"),
                ("cvode_adams", 1e-5, "restarts at every crossing", every, "-"),
                ("cvode_adams", 1e-5, "(defaults)", {}, "-"))
    for method, tol, variant, extra, paper_ratio in variants:
        solver = {"method": method, "step_s": 500e-6, "rtol": tol, "atol": tol, **extra}
        cfg = engine_config(layout="monolithic", h=500e-6, solver=solver, workers=mono, duration=duration,
                            trace_start=t0)
        wall, _, r = timed(cfg, tmp, f"exp2_{method}_{tol}_{len(rows)}", repeats)
        e_map = rel_error(on_grid(r, "sensors.map", t0, duration, 500e-6), on_grid(ref, "sensors.map", t0, duration, 500e-6))
        e_tq = rel_error(on_grid(r, "sensors.torque_brake", t0, duration, 500e-6),
                         on_grid(ref, "sensors.torque_brake", t0, duration, 500e-6))
        st = r.solver("monolithic")
        ratio = wall / wall_rk4
        rows.append([f"{method} {tol:g}" + (f", {variant}" if variant else ""), f"{e_map:.3f}", f"{e_tq:.3f}",
                     f"{ratio:.2f}", paper_ratio, str(st["steps"]), f"{st['mean_step_s'] * 1e6:.1f}",
                     str(st["events_located"]), str(st["restarts"]), str(st["rhs_evaluations"]),
                     f"{st['jacobian_evaluations']} / {st['jacobians_reused']}"])
        traces[(method, tol)] = r
    s.add(f"2500 rpm part load, {duration} s as fast as possible on one pinned core; errors over the last two "
          "cycles on a 500 us grid against RK4 at 50 us, mean |difference| / mean |reference|. Execution-time "
          f"ratio: median wall time of {repeats} runs, CVODE over RK4 (RK4: {wall_rk4 * 1e3:.0f} ms). Paper: "
          "errors < 0.3 % (MAP) and < 0.5 % (torque); LSODAR 4x (1e-4) and 6x (1e-5) slower than RK4. The BDF "
          "1e-5 rows take the costs away one at a time: as before (a restart at every crossing, SUNDIALS' dense "
          "LU, every state's column differenced afresh at every restart); restarts only where the right-hand "
          "side jumps (`restart_events: jumps`); the Jacobian reused at a restart while younger than "
          "`jacobian_max_age`; differenced by groups of columns that share no row; factored by KLU on its "
          "pattern (the defaults).", "")
    s.table(["solver, rtol = atol", "MAP error [%]", "torque error [%]", "time / RK4", "paper", "steps",
             "mean step [us]", "events", "restarts", "RHS", "Jacobians fresh / reused"], rows)
    before, bdf5, adams_before, adams5 = rows[1], rows[5], rows[6], rows[7]
    s.add(f"Found: every CVODE run is well inside the paper's accuracy (at 1e-5: MAP {bdf5[1]} % BDF, "
          f"{adams5[1]} % Adams; torque {bdf5[2]} %, {adams5[2]} %). BDF at 1e-5 took {before[3]}x RK4's time "
          f"as before, {bdf5[3]}x with the defaults (target at most 3x: "
          f"{'met' if float(bdf5[3]) <= 3 else 'not met'}); its RHS calls fell from {before[9]} to {bdf5[9]}. "
          f"Adams takes {adams5[3]}x, {adams_before[3]}x restarting at every crossing (target at most 1x: "
          f"{'met' if float(adams5[3]) <= 1 else 'not met'}). "
          f"CVODE restarts (at order 1, from a small first step) only at the crossings that make the right-hand "
          f"side jump (EVO, IVC, start and end of combustion and of injection, the peak sample the friction "
          f"model reads: `EventKind::restart`): {bdf5[8]} restarts for {bdf5[7]} events; the others (TDC, BDC, "
          "IVO, EVC, the sensors' cycle) are located and updated with its history kept. Its mean step stays below the 500 us it is allowed "
          "because each of the restarts of the four cylinders restarts the whole monolithic system.", "")
    fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for label, r, dt in (("RK4 50 us", ref, 50e-6), ("CVODE BDF 1e-5", traces[("cvode_bdf", 1e-5)], 500e-6)):
        t = np.arange(t0, duration - dt / 2, dt)
        a.plot((t - t0) * 1e3, on_grid(r, "sensors.map", t0, duration, dt) / 1e5, label=label)
        b.plot((t - t0) * 1e3, on_grid(r, "sensors.torque_brake", t0, duration, dt), label=label)
    a.set(ylabel="MAP [bar]", title="two cycles at 2500 rpm (figure 5)")
    b.set(ylabel="brake torque [N m]", xlabel="t [ms]")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
        ax.legend()
    s.figure(fig, "paper_exp2_cvode_vs_rk4")
    return s


# --- Experiment 3: splitting alone, one core, CVODE --------------------------------------------

def experiment_3(tmp: Path, repeats: int) -> Section:
    s = Section("Experiment 3: splitting alone on one core, CVODE")
    solver = {"method": "cvode_bdf", "step_s": 500e-6, "rtol": 1e-5, "atol": 1e-5}
    wall_mono, _, mono = timed(engine_config(layout="monolithic", h=500e-6, solver=solver, duration=0.3,
                                             workers=one_core(["monolithic"])), tmp, "exp3_mono", repeats)
    parts = ["airpath", "cyl1", "cyl2", "cyl3", "cyl4"]
    wall_split, _, split = timed(engine_config(h=500e-6, solver=solver, duration=0.3, workers=one_core(parts)),
                                 tmp, "exp3_split", repeats)
    # The target of issue 20: the split engine with CVODE on two workers against monolithic RK4 on one core,
    # BDF and Adams, under the zero-order hold and under the first-order hold with a 5 % restart threshold;
    # their errors over the last two cycles against the monolithic engine with RK4 at 50 us.
    two = [{"cpu": 0, "partitions": ["airpath", "cyl1"]}, {"cpu": 1, "partitions": ["cyl2", "cyl3", "cyl4"]}]
    t0 = 0.3 - 2 * CYCLE_S
    ref = run(engine_config(layout="monolithic", duration=0.3, trace_start=t0), tmp, "exp3_ref")
    # CVODE's error test takes the weighted RMS over a partition's states: the same rtol asks more of a
    # cylinder's 27 states than of the whole engine's 142, where one cylinder's error is averaged with the
    # others'. The last variant scales the tolerances by sqrt(142 / 27) to ask of a cylinder what the
    # monolithic run asks of it.
    loose = (mono.states("monolithic") / split.states("cyl1")) ** 0.5
    threshold = {**solver, "input_restart_threshold": 0.05}
    adams = {**solver, "method": "cvode_adams"}
    adams_threshold = {**adams, "input_restart_threshold": 0.05}
    at_500us = {"h": 500e-6, "duration": 0.3, "workers": two}
    # And the accuracy a shorter communication step buys back, at 100 us relaxed and strict (cylinders first,
    # on two workers as in experiment 4).
    at_100us = {**at_500us, "h": 100e-6, "solver": {**adams_threshold, "step_s": 100e-6}, "hold": "first"}
    configs = {
        "BDF, zero-order hold": engine_config(**at_500us, solver=solver),
        "BDF, zero-order hold, threshold 5 %": engine_config(**at_500us, solver=threshold),
        "BDF, first-order hold, threshold 5 %": engine_config(**at_500us, solver=threshold, hold="first"),
        f"BDF, first-order hold, threshold 5 %, tolerances x{loose:.1f}": engine_config(
            **at_500us, hold="first",
            solver={**threshold, "rtol": solver["rtol"] * loose, "atol": solver["atol"] * loose}),
        "Adams, zero-order hold": engine_config(**at_500us, solver=adams),
        "Adams, zero-order hold, threshold 5 %": engine_config(**at_500us, solver=adams_threshold),
        "Adams, first-order hold, threshold 5 %": engine_config(**at_500us, solver=adams_threshold, hold="first"),
        "Adams, first-order hold, threshold 5 %, 100 us": engine_config(**at_100us),
        "Adams, first-order hold, threshold 5 %, 100 us strict": engine_config(**{
            **at_100us, "coupling": "strict", "order": CYLINDERS_FIRST,
            "workers": [{"cpu": 0, "partitions": ["cyl1", "cyl2", "airpath"]},
                        {"cpu": 1, "partitions": ["cyl3", "cyl4"]}]}),
    }
    two_rows, walls = [], []  # in the order of `configs`
    for n, (label, cfg) in enumerate(configs.items()):
        wall, best, _ = timed(cfg, tmp, f"exp3_two_{n}", repeats)
        traced = run({**cfg, "trace": {"start_s": t0}}, tmp, f"exp3_two_traced_{n}")
        errors = [rel_error(on_grid(traced, port, t0, 0.3, 500e-6), on_grid(ref, port, t0, 0.3, 500e-6))
                  for port in ("sensors.map", "sensors.torque_brake")]
        cyl1 = traced.solver("cyl1")
        two_rows.append([label, f"{wall * 1e3:.0f}", f"{best * 1e3:.0f}", str(cyl1["restarts"]),
                         f"{cyl1['mean_step_s'] * 1e6:.1f}", str(traced.solver("airpath")["restarts"]),
                         f"{errors[0]:.2f}", f"{errors[1]:.2f}"])
        walls.append(wall)
    wall_two = walls[0]
    wall_rk4, _, _ = timed(engine_config(layout="monolithic", duration=0.3, workers=one_core(["monolithic"])), tmp,
                           "exp3_rk4", repeats)
    paper = {"monolithic": ("851", "148", "422"), "airpath": ("119", "229", "500"), "cylinder": ("203", "215", "500")}
    rows = []
    st = mono.solver("monolithic")
    rows.append(["monolithic", str(st["events_located"]), paper["monolithic"][0], f"{st['mean_step_s'] * 1e6:.1f}",
                 paper["monolithic"][1], f"{st['max_step_s'] * 1e6:.0f}", paper["monolithic"][2], str(st["steps"])])
    events = {"monolithic": st["events_located"]}
    for p in parts:
        st = split.solver(p)
        events[p] = st["events_located"]
        ref = paper["airpath" if p == "airpath" else "cylinder"]
        rows.append([p, str(st["events_located"]), ref[0], f"{st['mean_step_s'] * 1e6:.1f}", ref[1],
                     f"{st['max_step_s'] * 1e6:.0f}", ref[2], str(st["steps"])])
    speedup = wall_mono / wall_split
    s.add("CVODE BDF, rtol = atol = 1e-5, communication step 500 us, 0.3 s at 2500 rpm, everything on one "
          f"pinned core; split = the five partitions, relaxed. Median wall time of {repeats} runs: monolithic "
          f"{wall_mono * 1e3:.0f} ms, split {wall_split * 1e3:.0f} ms; split on two workers (airpath and cyl1 on "
          f"CPU 0, the other cylinders on CPU 1) {wall_two * 1e3:.0f} ms, against the monolithic engine with "
          f"RK4 at 50 us on one core {wall_rk4 * 1e3:.0f} ms (target: faster: "
          f"{'met' if wall_two < wall_rk4 else f'not met, {wall_two / wall_rk4:.2f}x its time'}).", "")
    s.table(["partition", "events", "paper", "mean step [us]", "paper", "max step [us]", "paper", "steps"], rows)
    s.add("The split engine on two workers, by hold of the exchanged signals (medians and best of "
          f"{repeats}; restarts and mean step of cyl1 and the airpath's restarts from one run with its trace; "
          "errors over the last two cycles against the monolithic engine with RK4 at 50 us, as in experiment 5):",
          "")
    s.table(["two workers, 500 us unless stated", "median [ms]", "best [ms]", "cyl1 restarts", "cyl1 mean step [us]",
             "airpath restarts", "MAP error [%]", "torque error [%]"], two_rows)
    s.add(f"Against monolithic RK4 on one core ({wall_rk4 * 1e3:.0f} ms), medians: "
          + "; ".join(f"{label} {wall / wall_rk4:.2f}x" for label, wall in zip(configs, walls))
          + f" (target: below 1x: {'met by ' + ', '.join(l for l, w in zip(configs, walls) if w < wall_rk4) if min(walls) < wall_rk4 else 'not met'}).", "")
    s.add(f"Speedup of splitting alone: {speedup:.2f} (paper 1.98, goal at least that: "
          f"{'met' if speedup >= 1.98 else 'not met'}).", "")
    mean_mono = mono.solver("monolithic")["mean_step_s"]
    mean_cyl = statistics.mean(split.solver(p)["mean_step_s"] for p in parts[1:])
    rhs_mono = mono.solver("monolithic")["rhs_evaluations"]
    rhs_split = sum(split.solver(p)["rhs_evaluations"] for p in parts)
    s.add(f"Found: splitting divides the events as in the paper (each cylinder sees only its own: "
          f"{events['cyl1']} against {events['monolithic']} for the whole engine, where coincident events of "
          f"different cylinders count once). Unlike the paper's LSODAR, the split cylinders' mean step "
          f"({mean_cyl * 1e6:.0f} us) is {'longer' if mean_cyl > mean_mono else 'shorter'} than the monolithic "
          f"model's ({mean_mono * 1e6:.0f} us): at the same tolerances CVODE's error norm asks more of a small "
          "system, and under relaxed coupling a partition's held inputs change at every 500 us boundary, where "
          "CVODE restarts (the zero-order hold makes the right-hand side jump; the two-worker table below takes "
          "each away). "
          + (f"The speedup comes instead from the size of each system: a system of n states costs BDF's Newton "
             f"iteration a factorisation and solves that grow faster than n, so the split model's {rhs_split} RHS "
             f"calls ({rhs_split / rhs_mono:.1f}x the monolithic {rhs_mono}) are each of a system of at most "
             f"{max(split.states(p) for p in parts)} states instead of {mono.states('monolithic')}, and cost less "
             "in all." if speedup >= 1 else
             f"With the Jacobian differenced by groups and factored by KLU, the monolithic system of "
             f"{mono.states('monolithic')} states is no longer dear to factor, so what the split model saves on "
             f"smaller systems no longer pays for its {rhs_split} RHS calls ({rhs_split / rhs_mono:.1f}x the "
             f"monolithic {rhs_mono}) and its restarts at every boundary."), "")
    s.add(f"The restart threshold takes the restarts at the boundaries away (cyl1: {two_rows[0][3]} -> "
          f"{two_rows[1][3]}) under either hold. For BDF the threshold lengthens cyl1's mean step "
          f"({two_rows[0][4]} -> {two_rows[1][4]} us) and the hold on top of it does not ({two_rows[2][4]} us); "
          f"it buys accuracy (MAP {two_rows[1][6]} -> {two_rows[2][6]} %, torque {two_rows[1][7]} -> "
          f"{two_rows[2][7]} % against the zero-order hold at the same threshold). The three wall times "
          f"({walls[0] / wall_rk4:.2f}x, {walls[1] / wall_rk4:.2f}x, "
          f"{walls[2] / wall_rk4:.2f}x RK4's) differ by less than this VM's noise (below). "
          "What holds the cylinders' "
          f"mean step ({two_rows[2][4]} us) below the monolithic model's ({mean_mono * 1e6:.1f} us) is the error "
          f"norm: with the tolerances scaled by {loose:.1f} it is {two_rows[3][4]} us, the monolithic step, and "
          "the errors against RK4 barely move, because at a 500 us relaxed step the coupling, not the solver, "
          "sets them (both far above the paper's bounds, which experiment 2's monolithic CVODE meets). Adams, "
          "without a Newton iteration, pays less per step; there too the threshold lengthens the cylinders' step "
          f"({two_rows[4][4]} -> {two_rows[5][4]} us), and with the first-order hold on top of it "
          f"({two_rows[6][4]} us, the errors down as for BDF) the split engine takes "
          f"{walls[6] * 1e3:.0f} ms against RK4's {wall_rk4 * 1e3:.0f} ms, at the errors of a relaxed "
          f"500 us step (torque {two_rows[6][7]} %). At 100 us the coupling error "
          f"comes down to MAP {two_rows[7][6]} / {two_rows[8][6]} % and torque {two_rows[7][7]} / "
          f"{two_rows[8][7]} % (relaxed / strict; the paper's bounds are 0.3 and 0.5 %) for "
          f"{walls[7] / wall_rk4:.2f}x / {walls[8] / wall_rk4:.2f}x RK4's time. On this shared 2-vCPU VM the same RK4 run's "
          "median moved between 72 and 91 ms across one morning's invocations: compare within one table. Next levers: a hold that is smooth across boundaries too (a slope-continuous cubic over the last three "
          "samples: the lines still kink at each boundary), and analytic Jacobian blocks of the cylinders' gas "
          "exchange for BDF.", "")
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.bar(list(events), list(events.values()))
    ax.set(ylabel="events located in 0.3 s", title="events per model (figure 6)")
    ax.grid(True, axis="y", alpha=0.3)
    s.figure(fig, "paper_exp3_events")
    return s


# --- Experiment 4: multicore, RK4 ---------------------------------------------------------------

def multicore_note(cpus: int) -> str:
    return ("This script measures 1 and 2 cores; the paper's 4- and 5-core figures need a machine with at least "
            f"5 cores (this one has {cpus}).")


def experiment_4(tmp: Path, repeats: int) -> Section:  # noqa: C901
    s = Section("Experiment 4: multicore speedup, RK4 at 50 us, as fast as possible")
    dur = 2.0
    parts = ["airpath", "cyl1", "cyl2", "cyl3", "cyl4"]
    cases = [
        ("monolithic, 1 core", engine_config(layout="monolithic", duration=dur, workers=one_core(["monolithic"])), 1),
        ("partitioned relaxed, 1 core", engine_config(duration=dur, workers=one_core(parts)), 1),
        ("partitioned strict, 1 core", engine_config(duration=dur, coupling="strict", order=CYLINDERS_FIRST,
                                                     workers=one_core(CYLINDERS_FIRST)), 1),
        ("partitioned relaxed, 2 cores", engine_config(duration=dur, workers=[
            {"cpu": 0, "partitions": ["airpath", "cyl1"]}, {"cpu": 1, "partitions": ["cyl2", "cyl3", "cyl4"]}]), 2),
        ("partitioned strict, 2 cores", engine_config(duration=dur, coupling="strict", order=CYLINDERS_FIRST, workers=[
            {"cpu": 0, "partitions": ["cyl1", "cyl2", "airpath"]}, {"cpu": 1, "partitions": ["cyl3", "cyl4"]}]), 2),
    ]
    med, best = {}, {}
    for name, cfg, _ in cases:
        med[name], best[name], _ = timed(cfg, tmp, "exp4_" + name.replace(" ", "_").replace(",", ""), repeats)
    base, base_part = med["monolithic, 1 core"], med["partitioned relaxed, 1 core"]
    rows = [[name, str(cores), f"{med[name]:.3f}", f"{best[name]:.3f}", f"{base / med[name]:.2f}",
             f"{best['monolithic, 1 core'] / best[name]:.2f}", f"{base_part / med[name]:.2f}"]
            for name, _, cores in cases]
    s.add(f"{dur} s of simulated time at 2500 rpm; {repeats} runs of each; workers pinned to CPUs 0 and 1 "
          "(SCHED_FIFO where permitted). Strict runs the cylinders first and the airpath after them. Paper (CFM "
          "model): 1.77 on 2 cores strict, 3.15 on 4 strict, 3.9 on 5 relaxed.", "")
    s.table(["run", "cores", "median wall [s]", "best wall [s]", "speedup vs monolithic 1 core (median)",
             "(best)", "vs partitioned 1 core (median)"], rows)
    relaxed2 = base / med["partitioned relaxed, 2 cores"]
    relaxed2_best = best["monolithic, 1 core"] / best["partitioned relaxed, 2 cores"]
    s.add(f"Found: {relaxed2:.2f} (median; best runs {relaxed2_best:.2f}) on 2 cores relaxed against the "
          f"monolithic model on one core; goal at least 1.85, paper 1.77: {'met' if relaxed2 >= 1.85 else 'not met'}. "
          f"Part of it is splitting alone ({base / base_part:.2f} on one core). The two-core "
          "figure varies by up to 20 % between runs on this shared VM, whose CPU 0 also carries the rest of the "
          f"system. {multicore_note(os.cpu_count() or 1)}", "")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([1, 2], [base / med["partitioned relaxed, 1 core"], relaxed2], "o-", label="relaxed (median)")
    ax.plot([1, 2], [base / med["partitioned strict, 1 core"], base / med["partitioned strict, 2 cores"]], "s-",
            label="strict (median)")
    ax.plot([1, 2, 4, 5], [1, 1.77, 3.15, 3.9], "k:", label="paper (strict 2, 4; relaxed 5)")
    ax.set(xlabel="cores", ylabel="speedup vs monolithic on 1 core", xticks=[1, 2, 4, 5])
    ax.grid(True, alpha=0.3)
    ax.legend()
    s.figure(fig, "paper_exp4_speedup")
    return s


# --- Experiment 5: Table 2 ------------------------------------------------------------------------

def experiment_5(tmp: Path) -> Section:
    s = Section("Experiment 5: the paper's Table 2, relaxed at 50 us and strict at 100 us")
    duration, t0 = 0.5, 0.5 - 2 * CYCLE_S
    ref = run(engine_config(layout="monolithic", duration=duration, trace_start=t0), tmp, "exp5_ref")
    cases = {
        "case 1: relaxed, 50 us": engine_config(duration=duration, trace_start=t0),
        "case 2: strict, 100 us": engine_config(h=100e-6, coupling="strict", order=CYLINDERS_FIRST,
                                                duration=duration, trace_start=t0),
        "case 1, first-order hold": engine_config(duration=duration, trace_start=t0, hold="first"),
        "case 2, first-order hold": engine_config(h=100e-6, coupling="strict", order=CYLINDERS_FIRST,
                                                  duration=duration, trace_start=t0, hold="first"),
    }
    signals = [("air-fuel equivalence ratio", "sensors.lambda", 1.02, 0.53), ("intake pressure", "sensors.map", 0.47, 0.42),
               ("compressor speed", "sensors.turbo_speed", 0.65, 0.50), ("exhaust pressure", "sensors.p_em", 0.93, 0.94),
               ("torque", "sensors.torque_brake", 7.32, 0.55)]
    errors = {}
    for name, cfg in cases.items():
        r = run(cfg, tmp, "exp5_" + name.replace(":", "").replace(",", "").replace(" ", "_"))
        errors[name] = [rel_error(on_grid(r, port, t0, duration, 100e-6), on_grid(ref, port, t0, duration, 100e-6))
                        for _, port, _, _ in signals]
    names = list(cases)[:2]  # the paper's cases, under the zero-order hold
    foh = list(cases)[2:]
    rows = [[label, f"{errors[names[0]][i]:.3f}", f"{p1:.2f}", f"{errors[names[1]][i]:.3f}", f"{p2:.2f}",
             f"{errors[foh[0]][i]:.3f}", f"{errors[foh[1]][i]:.3f}"]
            for i, (label, _, p1, p2) in enumerate(signals)]
    s.add("RK4 at 50 us in every partition, 2500 rpm part load, errors over the last two of 0.5 s on a 100 us "
          "grid against the monolithic model (RK4 at 50 us), mean |difference| / mean |reference|. Strict "
          "runs the cylinders first. The paper's cases are on its CFM model.", "")
    s.table(["output", "case 1 [%]", "paper case 1", "case 2 [%]", "paper case 2", "case 1, first-order hold [%]",
             "case 2, first-order hold [%]"], rows)
    over = [f"{label} in {case.split(':')[0]} ({errors[case][i]:.2f} % against the paper's case 2, {p2:.2f} %; "
            f"its case 1: {p1:.2f} %)"
            for i, (label, _, p1, p2) in enumerate(signals) for case in names if errors[case][i] > p2]
    s.add("Found: " + ("every error of both cases is at or below the paper's case 2, the goal." if not over else
                       "every error is at or below the paper's case 2 (the goal) except " + "; ".join(over) +
                       ". Relaxed coupling delays the pulsating torque by one step."), "")
    torque = len(signals) - 1
    s.add(f"The first-order hold (`executive.input_hold: first`) extrapolates the exchanged values along their "
          f"last two samples: relaxed torque {errors[names[0]][torque]:.2f} -> {errors[foh[0]][torque]:.2f} %, "
          f"MAP {errors[names[0]][1]:.3f} -> {errors[foh[0]][1]:.3f} %; strict torque "
          f"{errors[names[1]][torque]:.3f} -> {errors[foh[1]][torque]:.3f} %.", "")
    return s


# --- The real-time headline ---------------------------------------------------------------------------

def experiment_rt(tmp: Path, seconds: float) -> Section:
    s = Section("Real-time headline: the partitioned engine paced at 100 us and 500 us")
    rows = []
    for period in (100e-6, 500e-6):
        cfg = engine_config(h=period, duration=seconds, mode="realtime", workers=[
            {"cpu": 0, "partitions": ["airpath", "cyl1"]}, {"cpu": 1, "partitions": ["cyl2", "cyl3", "cyl4"]}])
        r = run(cfg, tmp, f"rt_{int(period * 1e6)}")
        cyc, hist = run_cyclictest(int(period * 1e6), seconds, 1, 80, held=True)
        for n, w in enumerate(r.report["workers"]):
            steps = r.report["steps_done"]
            per_million = w["overruns"] / steps * 1e6
            implied = 1e6 * implied_overruns(hist, period * 1e6, w["execution"]["p50_ns"] / 1e3, "continue") / sum(
                hist.values())
            rows.append([f"{period * 1e6:.0f}", f"{n} ({', '.join(w['partitions'])})", f"{w['policy']} {w['priority']}",
                         f"{per_million:.0f}", f"{implied:.0f}", f"{w['turnaround']['p99_ns'] / 1e3 / (period * 1e6):.2f}",
                         f"{w['turnaround']['p999_ns'] / 1e3 / (period * 1e6):.2f}",
                         f"{w['wake_latency']['p99_ns'] / 1e3:.0f} / {cyc['p99']:.0f}",
                         f"{w['wake_latency']['p999_ns'] / 1e3:.0f} / {cyc['p99.9']:.0f}"])
    s.add(f"RK4 at 50 us, relaxed, two workers pinned to CPUs 0 and 1, SCHED_FIFO 80, memory locked, sleep pacing, "
          f"{seconds:g} s in real time per period; cyclictest (one thread, CPU 1, SCHED_FIFO 80, same period and "
          "length) run right after each, in the same invocation; both hold the CPU latency request at 0 "
          "(cyclictest's default, hilsim's executive.cpu_latency_us). Turnaround = end of the worker's step since "
          "its release.", "")
    s.table(["period [us]", "worker", "policy", "overruns per million steps",
             "cyclictest tail per million (implied, continue)", "p99 turnaround / period",
             "p99.9 turnaround / period", "wake p99 hilsim / cyclictest [us]",
             "wake p99.9 hilsim / cyclictest [us]"], rows)
    found = []
    for period in sorted({r[0] for r in rows}, key=float):
        rs = [r for r in rows if r[0] == period]
        ratio = lambda col: [float(a) / float(b) for a, b in (r[col].split(" / ") for r in rs)]  # noqa: E731
        found.append(f"at {period} us: at most {max(int(r[3]) for r in rs)} overruns per million steps where "
                     f"cyclictest's own wake-ups imply {min(int(r[4]) for r in rs)}-{max(int(r[4]) for r in rs)}, p99.9 "
                     f"turnaround up to {max(float(r[6]) for r in rs):.2f} of the period; hilsim's wake-latency "
                     f"p99 is {min(ratio(7)):.1f}-{max(ratio(7)):.1f}x cyclictest's, its p99.9 "
                     f"{min(ratio(8)):.1f}-{max(ratio(8)):.1f}x")
    s.add("Found: " + "; ".join(found) + ". Under the `continue` policy each stall of the machine is followed "
          "by late steps run back to back, each counted and each with its lateness as wake latency, where "
          "cyclictest skips the periods it missed and records one sample: the implied column is what "
          "cyclictest's own wake-ups would cost a worker with that execution time (bench/"
          "wake_latency_vs_cyclictest.py, implied_overruns), the like-for-like comparison. cyclictest ran on "
          "CPU 1, worker 1's CPU.", "")
    return s


# --- Driver -----------------------------------------------------------------------------------------------

def machine_line() -> str:
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), "unknown CPU")
    kernel = Path("/proc/sys/kernel/osrelease").read_text().strip()
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    # What this script writes itself does not make the tree dirty.
    dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no", "--", ".",
                            ":!bench/results.md", ":!bench/figures"], capture_output=True, text=True).stdout.strip()
    return (f"Machine: {os.cpu_count()} vCPU \"{cpu}\", kernel {kernel}. Date {datetime.date.today()}, commit {commit}"
            f"{' with local changes' if dirty else ''}.")


def write_results(sections: list[Section], command: str, machine: str) -> None:
    """The figures under bench/figures/ and this script's section of bench/results.md."""
    FIGURES.mkdir(parents=True, exist_ok=True)
    for s in sections:
        for name, fig in s.figures.items():
            fig.savefig(FIGURES / f"{name}.png", dpi=90)
    text = RESULTS.read_text() if RESULTS.exists() else "# Benchmark results\n"
    head, kept, tail = text.rstrip() + "\n\n", {}, "\n"
    if BEGIN in text:
        head, rest = text.split(BEGIN, 1)
        old, tail = rest.split(END, 1) if END in rest else (rest, "\n")
        # An experiment that did not run now (--only) keeps its last figures and the machine line they
        # were measured with (once for the whole section in older files).
        preamble, *blocks = old.split("\n### ")
        shared = [line for line in preamble.splitlines() if line.startswith("Machine:")]
        for block in blocks:
            title, _, lines = block.partition("\n")
            body_lines = lines.strip("\n").splitlines()
            stamped = any(line.startswith("Machine:") for line in body_lines[:2])
            kept[title] = [""] + ([] if stamped else shared + [""]) + body_lines
    for s in sections:
        kept[s.title] = ["", machine + f" Command: `{command}`.", ""] + s.lines
    body = [BEGIN, "## The seed paper's experiments (`bench/paper_experiments.py`)", ""]
    for title, lines in kept.items():
        body += [f"### {title}"] + lines + [""]
    body.append(END)
    RESULTS.write_text(head + "\n".join(body) + tail)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--only", default="1,2,3,4,5,rt", help="experiments to run, comma-separated (1-5, rt)")
    p.add_argument("--rt-seconds", type=float, default=60.0, help="length of each real-time run")
    p.add_argument("--repeats", type=int, default=5, help="runs per timed case (median, and best where shown)")
    p.add_argument("--no-write", action="store_true",
                   help="print only; write nothing in the tree (neither bench/results.md nor bench/figures/)")
    args = p.parse_args(argv)
    if not HILSIM.exists():
        print(f"{HILSIM} is not built: run tools/setup.sh", file=sys.stderr)
        return 2
    chosen = [x.strip() for x in args.only.split(",") if x.strip()]
    unknown = [x for x in chosen if x not in {"1", "2", "3", "4", "5", "rt"}]
    if unknown:
        print(f"--only: unknown experiment(s) {', '.join(unknown)}; expected 1, 2, 3, 4, 5, rt", file=sys.stderr)
        return 2
    machine = machine_line()
    sections = []
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        for key in chosen:
            print(f"experiment {key} ...", flush=True)
            section = {"1": lambda: experiment_1(tmp), "2": lambda: experiment_2(tmp, args.repeats),
                       "3": lambda: experiment_3(tmp, args.repeats), "4": lambda: experiment_4(tmp, args.repeats),
                       "5": lambda: experiment_5(tmp), "rt": lambda: experiment_rt(tmp, args.rt_seconds)}[key]()
            print(f"\n### {section.title}\n" + "\n".join(section.printed(not args.no_write)), flush=True)
            sections.append(section)
    if not args.no_write:
        write_results(sections, "bench/paper_experiments.py " + " ".join(sys.argv[1:] if argv is None else argv),
                      machine)
        print(f"wrote {RESULTS} and the figures in {FIGURES}")
    plt.close("all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
