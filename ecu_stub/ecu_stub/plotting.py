"""PNG plots of a run's outputs."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")  # files only, never a window
import matplotlib.pyplot as plt  # noqa: E402

from .run_folder import Trace  # noqa: E402


def plot_outputs(trace: Trace, path: Path, columns: list[str] | None = None) -> Path:
    """One panel per unit, every chosen column against time."""
    series = []
    for c in columns or trace.columns:
        unit = c.rsplit("[", 1)[-1].rstrip("]") if "[" in c else ""
        series.append((c.split(" [")[0], unit, trace.time_s, trace.column(c)))
    return plot_series(series, path)


def plot_series(series: list[tuple[str, str, np.ndarray, np.ndarray]], path: Path) -> Path:
    """(label, unit, t, y) curves, each on its own time base, one panel per unit."""
    by_unit: dict[str, list[tuple[str, np.ndarray, np.ndarray]]] = {}
    for label, unit, t, y in series:
        by_unit.setdefault(unit, []).append((label, t, y))
    fig, axes = plt.subplots(len(by_unit), 1, sharex=True, squeeze=False,
                             figsize=(8, 2.5 + 2.0 * len(by_unit)))
    for ax, (unit, curves) in zip(axes[:, 0], by_unit.items()):
        for label, t, y in curves:
            ax.plot(t, y, label=label)
        ax.set_ylabel(unit)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1, 0].set_xlabel("simulated time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_timing(report: dict, step_timing_csv: Path, path: Path) -> Path:
    """Histograms of wake latency, execution and turnaround per worker (from
    the report's histogram bins) and execution time over the run."""
    header = step_timing_csv.read_text().split("\n", 1)[0].split(",")
    data = np.loadtxt(step_timing_csv, delimiter=",", skiprows=1, ndmin=2)
    workers = report["workers"]
    fig, axes = plt.subplots(len(workers) + 1, 1, figsize=(9, 3 + 2.6 * len(workers)), squeeze=False)
    period_us = report["communication_step_s"] / report["realtime_factor"] * 1e6
    for n, (ax, w) in enumerate(zip(axes[:-1, 0], workers)):
        for label in ("wake_latency", "execution", "turnaround"):
            bins = w[label]["histogram_bins_lo_hi_count"]
            if not bins:
                continue
            edges = np.array([b[0] for b in bins] + [bins[-1][1]], dtype=float) / 1e3
            counts = np.array([b[2] for b in bins], dtype=float)
            ax.stairs(counts, edges, label=label.replace("_", " "))
        ax.axvline(period_us, color="red", linestyle="--", linewidth=1, label="period")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("[us]")
        ax.set_ylabel("steps")
        ax.set_title(f"worker {n} ({', '.join(w['partitions'])}), {w['overruns']} overruns", fontsize="medium")
        ax.legend(fontsize="small")
    ax = axes[-1, 0]
    for n in range(len(workers)):
        column = header.index(f"w{n} execution [us]")
        ax.plot(data[:, 0], data[:, column], linewidth=0.6, label=f"worker {n} execution")
    ax.axhline(period_us, color="red", linestyle="--", linewidth=1, label="period")
    ax.set_xlabel("communication step")
    ax.set_ylabel("[us]")
    ax.set_yscale("log")
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
