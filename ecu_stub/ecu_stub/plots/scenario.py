"""PNG of a scenario run: pedal and throttle, MAP and boost, lambda, torque,
speed and wastegate over simulated time."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..bus.recording import Recording  # noqa: E402

PANELS = [
    ("pedal, throttle [%]", ["PedalPos", "ThrottleCmd", "ThrottlePos"]),
    ("pressure [kPa]", ["MAP", "BoostPressure", "ecu.boost_target"]),
    ("lambda [-]", ["Lambda"]),
    ("torque [N m]", ["TorqueBrake", "TorqueIndicated"]),
    ("speed [rpm]", ["EngineSpeed", "SpeedSetpoint"]),
    ("wastegate [%]", ["WastegateCmd", "WastegatePos"]),
]


def plot_scenario(rec: Recording, title: str, path: Path) -> Path:
    t = rec.column("t")
    fig, axes = plt.subplots(len(PANELS), 1, sharex=True, figsize=(9, 12))
    for ax, (label, signals) in zip(axes, PANELS):
        for s in signals:
            if s in rec.columns:
                ax.plot(t, rec.column(s), label=s, linewidth=1.0)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[0].set_title(title)
    axes[-1].set_xlabel("simulated time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
