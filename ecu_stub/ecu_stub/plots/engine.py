"""Plots of an engine run: cylinder pressure against crank angle, cylinder 1's
p-V diagram, and MAP and brake torque over the last two engine cycles."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")  # files only, never a window
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from .series import plain_log_ticks  # noqa: E402
from ..common.run_folder import RunFolderError, Trace  # noqa: E402

CYCLE_RAD = 4 * math.pi  # one four-stroke cycle, 720 CAD
CYLINDERS = ("cyl1", "cyl2", "cyl3", "cyl4")
# The ports the figures read, whichever partition holds them.
ENGINE_PORTS = ("crankshaft.theta", *(f"{cyl}.p" for cyl in CYLINDERS), "cyl1.V", "sensors.engine_speed",
                "sensors.map", "sensors.torque_brake", "sensors.torque_brake_avg")


def _has_port(trace: Trace, name: str) -> bool:
    try:
        trace.port(name)
    except KeyError:
        return False
    return True


def last_cycles(trace: Trace, cycles: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows of the last `cycles` whole engine cycles, and their crank angle in
    degrees from the first one's start (0 = cylinder 1 firing TDC)."""
    theta = trace.port("crankshaft.theta")
    end = math.floor(theta[-1] / CYCLE_RAD) * CYCLE_RAD
    start = end - cycles * CYCLE_RAD
    if start < theta[0]:
        raise RunFolderError(f"the run holds less than {cycles} whole engine cycles: run it longer")
    rows = np.nonzero((theta >= start) & (theta <= end))[0]
    return rows, np.degrees(theta[rows] - start)


def _point(trace: Trace, rows: np.ndarray, over: str) -> str:
    """The operating point of the plotted rows: their mean speed and MAP."""
    return (f"{np.mean(trace.port('sensors.engine_speed')[rows]):.0f} rpm, "
            f"MAP {np.mean(trace.port('sensors.map')[rows]) / 1e5:.2f} bar (means over {over})")


def engine_figures(trace: Trace) -> dict[str, Figure]:
    """The three figures by file name. The speed and MAP in the titles are
    means over the plotted cycles: at a dynamometer point the speed the
    dynamometer holds, not a mean that includes the run's start from
    crankshaft.speed0_rpm."""
    missing = [port for port in ENGINE_PORTS if not _has_port(trace, port)]
    if missing:
        raise RunFolderError(f"no {', '.join(missing)} in outputs.csv: is it a run of the engine model? (the "
                             "engine plots need each cylinder's pressure, cylinder 1's volume, the crank angle, "
                             "the speed, MAP and brake torque)")
    figs: dict[str, Figure] = {}
    rows, deg = last_cycles(trace, 1)
    point = _point(trace, rows, "the cycle")

    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    for cyl in CYLINDERS:
        ax.plot(deg, trace.port(f"{cyl}.p")[rows] / 1e5, label=cyl)
    ax.set_xlabel("crank angle [deg] (0 = cylinder 1 firing TDC; firing order 1-3-4-2)")
    ax.set_ylabel("cylinder pressure [bar]")
    ax.set_xlim(0, 720)
    ax.set_xticks(range(0, 721, 90))
    ax.set_title(f"Cylinder pressure over one cycle\n{point}")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)  # beside the peaks, never on them
    figs["engine_pressure.png"] = fig

    fig, ax = plt.subplots(figsize=(6, 5), layout="constrained")
    ax.loglog(trace.port("cyl1.V")[rows] * 1e3, trace.port("cyl1.p")[rows] / 1e5)
    plain_log_ticks(ax.xaxis)  # the volume spans one decade
    plain_log_ticks(ax.yaxis)
    ax.set_xlabel("cylinder volume [L]")
    ax.set_ylabel("cylinder pressure [bar]")
    ax.set_title(f"p-V diagram, cylinder 1\n{point}")
    ax.grid(True, which="both", alpha=0.3)
    figs["engine_pv.png"] = fig

    rows, deg = last_cycles(trace, 2)
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6), layout="constrained")
    ax1.plot(deg, trace.port("sensors.map")[rows] / 1e5)
    ax1.set_ylabel("MAP [bar]")
    ax1.grid(True, alpha=0.3)
    ax2.plot(deg, trace.port("sensors.torque_brake")[rows], label="instantaneous")
    ax2.plot(deg, trace.port("sensors.torque_brake_avg")[rows], label="cycle average (held)")
    ax2.set_ylabel("brake torque [N m]")
    ax2.set_xlabel("crank angle [deg]")
    ax2.set_xlim(0, 1440)
    ax2.set_xticks(range(0, 1441, 180))
    ax2.grid(True, alpha=0.3)
    ax2.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=2, frameon=False)  # between the panels
    ax1.set_title(f"MAP and brake torque over two cycles, {_point(trace, rows, 'them')}")
    figs["engine_map_torque.png"] = fig
    return figs


def plot_engine(trace: Trace, out_dir: Path) -> list[Path]:
    """Writes engine_pressure.png, engine_pv.png and engine_map_torque.png."""
    paths = []
    for name, fig in engine_figures(trace).items():
        paths.append(out_dir / name)
        fig.savefig(paths[-1], dpi=100)
        plt.close(fig)
    return paths
