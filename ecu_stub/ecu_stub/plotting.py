"""PNG plots of a run's outputs."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, never a window
import matplotlib.pyplot as plt  # noqa: E402

from .run_folder import Trace  # noqa: E402


def plot_outputs(trace: Trace, path: Path, columns: list[str] | None = None) -> Path:
    """One panel per unit, every chosen column against time."""
    chosen = columns or trace.columns
    by_unit: dict[str, list[str]] = {}
    for c in chosen:
        unit = c.rsplit("[", 1)[-1].rstrip("]") if "[" in c else ""
        by_unit.setdefault(unit, []).append(c)
    fig, axes = plt.subplots(len(by_unit), 1, sharex=True, squeeze=False,
                             figsize=(8, 2.5 + 2.0 * len(by_unit)))
    for ax, (unit, cols) in zip(axes[:, 0], by_unit.items()):
        for c in cols:
            ax.plot(trace.time_s, trace.column(c), label=c.split(" [")[0])
        ax.set_ylabel(unit)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1, 0].set_xlabel("simulated time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
