"""PNG plots of a run's outputs and its step timing.

Curves are grouped into panels by partition and unit; a panel holds curves of
one scale only (a pressure of 80 bar beside one of 0.3 bar would draw the
second as a flat line) and few enough for distinct colours and a legend that
fits beside it; pages hold a readable number of panels.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import matplotlib
import numpy as np

matplotlib.use("Agg")  # files only, never a window
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axis import Axis  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

from ..common.run_folder import Trace, split_column  # noqa: E402

PANELS_PER_PAGE = 6
CURVES_PER_PANEL = 6      # the default colour cycle has 10: colours never repeat within a panel
NAMED_CURVES = 3          # a panel with at most this many curves names them on its axis
SCALE_SPAN = 10.0         # largest ratio of magnitudes within one panel (lambda and AFR: 14.7)


class Series(NamedTuple):
    """One curve: "partition/component.port" (as -c and -s take it), its unit, t, y."""

    label: str
    unit: str
    t: np.ndarray
    y: np.ndarray

    @property
    def partition(self) -> str:
        return self.label.split("/", 1)[0] if "/" in self.label else ""

    @property
    def quantity(self) -> str:
        """The port's own name: "lambda" of "airpath/sensors.lambda"."""
        return self.label.rsplit("/", 1)[-1].rsplit(".", 1)[-1]

    @property
    def magnitude(self) -> float:
        finite = np.abs(self.y[np.isfinite(self.y)])
        return float(finite.max()) if finite.size else 0.0


def plain_log_ticks(axis: Axis) -> None:
    """Plain numbers on a log axis that holds its data: 1-2-5 per decade over
    up to two decades, decades over more. Where an axis spans about a decade
    the default labels every minor tick as "3x10^-1", and those run into each
    other."""
    lo, hi = axis.get_view_interval()
    axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0) if np.log10(hi / lo) <= 2 else (1.0,)))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(NullFormatter())


def unit_label(unit: str) -> str:
    """SI's "1" (dimensionless) reads as a number on an axis: write "-"; no unit
    at all (a log without its catalog) is unknown."""
    return {"1": "-", "": "?"}.get(unit, unit)


@dataclass(frozen=True)
class Panel:
    partition: str
    unit: str
    curves: list[Series]

    @property
    def ylabel(self) -> str:
        names = list(dict.fromkeys(c.quantity for c in self.curves))
        what = ", ".join(names) + " " if len(self.curves) <= NAMED_CURVES else ""
        return textwrap.fill(f"{what}[{unit_label(self.unit)}]", 28)


def panels(series: list[Series]) -> list[Panel]:
    """Panels by partition and unit (in the order the curves come), each group
    split into runs of one scale and those into panels of nearly equal size.
    A dimensionless group mixes unrelated quantities (lambda, efficiencies,
    pressure ratios): its panels hold only as many curves as their axis label
    can name."""
    groups: dict[tuple[str, str], list[Series]] = {}
    for s in series:
        groups.setdefault((s.partition, s.unit), []).append(s)
    result = []
    for (partition, unit), curves in groups.items():
        most = NAMED_CURVES if unit == "1" else CURVES_PER_PANEL
        order = {id(c): i for i, c in enumerate(curves)}
        for run in _scale_runs(curves):
            k = -(-len(run) // most)
            for i in range(k):
                chunk = run[i * len(run) // k:(i + 1) * len(run) // k]
                result.append(Panel(partition, unit, sorted(chunk, key=lambda c: order[id(c)])))  # column order
    return result


def _scale_runs(curves: list[Series]) -> list[list[Series]]:
    """The curves by magnitude, cut where one exceeds SCALE_SPAN times the
    smallest non-zero magnitude of its run."""
    runs: list[list[Series]] = []
    base = 0.0
    for s in sorted(curves, key=lambda c: c.magnitude):
        if not runs or (base > 0 and s.magnitude > SCALE_SPAN * base):
            runs.append([])
            base = 0.0
        runs[-1].append(s)
        base = base or s.magnitude
    return runs


def pages(series: list[Series]) -> list[list[Panel]]:
    """The panels, at most PANELS_PER_PAGE to a page."""
    all_panels = panels(series)
    return [all_panels[i:i + PANELS_PER_PAGE] for i in range(0, len(all_panels), PANELS_PER_PAGE)]


def page_figure(page: list[Panel], number: int, of: int) -> Figure:
    """One page: its panels over simulated time, legends beside them."""
    fig, axes = plt.subplots(len(page), 1, sharex=True, squeeze=False, layout="constrained",
                             figsize=(11, 0.8 + 2.0 * len(page)))
    for ax, panel in zip(axes[:, 0], page):
        for s in panel.curves:
            ax.plot(s.t, s.y, label=s.label, linewidth=1.0)
        ax.set_ylabel(panel.ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)
    axes[-1, 0].set_xlabel("simulated time [s]")
    title = ", ".join(dict.fromkeys(p.partition for p in page if p.partition))
    fig.suptitle(title + (f" (page {number} of {of})" if of > 1 else ""))
    return fig


def page_paths(path: Path, count: int) -> list[Path]:
    """`path` for one page, else path-1.png, path-2.png, ..."""
    if count == 1:
        return [path]
    return [path.with_name(f"{path.stem}-{n}{path.suffix}") for n in range(1, count + 1)]


def plot_series(series: list[tuple[str, str, np.ndarray, np.ndarray]], path: Path) -> list[Path]:
    """(label, unit, t, y) curves, each on its own time base; returns the pages
    written, each drawn and closed in turn (a large model has many)."""
    all_pages = pages([Series(*s) for s in series])
    # savefig gives a name without a suffix .png: the paths returned are the files written.
    paths = page_paths(path if path.suffix else path.with_suffix(".png"), len(all_pages))
    for n, (page, p) in enumerate(zip(all_pages, paths), start=1):
        fig = page_figure(page, n, len(all_pages))
        fig.savefig(p, dpi=100)
        plt.close(fig)
    return paths


def trace_series(trace: Trace, columns: list[str] | None = None) -> list[Series]:
    """The chosen columns ("partition/port", all by default) of outputs.csv."""
    result = []
    for c in columns or trace.columns:
        i = trace.index(c)
        result.append(Series(*split_column(trace.columns[i]), trace.time_s, trace.values[:, i]))
    return result


def timing_figure(report: dict, step_timing_csv: Path) -> Figure:
    """Histograms per worker (from the report's bins) and execution time over the
    run. As fast as possible there are no releases, hence no deadlines: only
    execution, as in hilsim's summary."""
    header = step_timing_csv.read_text().split("\n", 1)[0].split(",")
    data = np.loadtxt(step_timing_csv, delimiter=",", skiprows=1, ndmin=2)
    workers = report["workers"]
    realtime = report["mode"] == "realtime"
    labels = ("wake_latency", "execution", "turnaround") if realtime else ("execution",)
    fig, axes = plt.subplots(len(workers) + 1, 1, figsize=(9, 3 + 2.6 * len(workers)), squeeze=False,
                             layout="constrained")
    period_us = report["communication_step_s"] / report["realtime_factor"] * 1e6
    for n, (ax, w) in enumerate(zip(axes[:-1, 0], workers)):
        for label in labels:
            bins = w[label]["histogram_bins_lo_hi_count"]
            if not bins:
                continue
            edges = np.array([b[0] for b in bins] + [bins[-1][1]], dtype=float) / 1e3
            counts = np.array([b[2] for b in bins], dtype=float)
            ax.stairs(counts, edges, label=label.replace("_", " "))
        if realtime:
            ax.axvline(period_us, color="red", linestyle="--", linewidth=1, label="period")
        ax.set_xscale("log")
        ax.set_yscale("log")
        plain_log_ticks(ax.xaxis)
        plain_log_ticks(ax.yaxis)
        ax.set_xlabel("time per step [us]")
        ax.set_ylabel("steps")
        deadlines = f"{w['overruns']} overruns" if realtime else "as fast as possible: no deadlines"
        ax.set_title(f"worker {n} ({', '.join(w['partitions'])}), {deadlines}", fontsize="medium")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)
    ax = axes[-1, 0]
    for n in range(len(workers)):
        column = header.index(f"w{n} execution [us]")
        ax.plot(data[:, 0], data[:, column], linewidth=0.6, label=f"worker {n} execution")
    if realtime:
        ax.axhline(period_us, color="red", linestyle="--", linewidth=1, label="period")
    ax.set_xlabel("communication step")
    ax.set_ylabel("execution [us]")
    ax.set_yscale("log")
    plain_log_ticks(ax.yaxis)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)
    return fig


def plot_timing(report: dict, step_timing_csv: Path, path: Path) -> Path:
    fig = timing_figure(report, step_timing_csv)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
