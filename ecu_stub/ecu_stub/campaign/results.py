"""A campaign's results, from its runs' records: campaign.csv (a row per run:
the variation, the verdict, each assertion's deciding value, the wall time),
a merged junit.xml (a suite per run, a case per assertion) and campaign.png
(the chosen assertion's deciding value against each varied key), each written
whole or not at all (a second Ctrl-C while they are written)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

from ..common.run_folder import write_whole
from .spec import Campaign, RunSpec
from .run import ERROR, PASS, RunRecord
from ..scenario.outcome import Outcome
from ..scenario.verdict import junit_suite, write_junit_suites


AS_WRITTEN = "as written"


def _cell(v: Any) -> str:
    return v if isinstance(v, str) else json.dumps(v)


def _value(record: RunRecord, name: str) -> float:
    return next((float(o["value"]) for o in record.outcomes if o["name"] == name), math.nan)


def rows(campaign: Campaign, records: dict[str, RunRecord]) -> list[tuple[RunSpec, RunRecord | None]]:
    return [(spec, records.get(spec.run_id)) for spec in campaign.runs]


def write_csv(campaign: Campaign, records: dict[str, RunRecord], path: Path) -> None:
    """Runs not finished (a Ctrl-C) have the verdict NOT RUN."""
    def write(part: Path) -> None:
        with part.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["run", "scenario", *campaign.keys, "verdict", *campaign.assertions, "wall_s", "detail",
                        "folder"])
            for spec, r in rows(campaign, records):
                w.writerow([spec.run_id, Path(spec.scenario).name,
                            *(_cell(spec.variation.get(k, "")) for k in campaign.keys), r.status if r else "NOT RUN",
                            *(f"{_value(r, a):.6g}" if r else "" for a in campaign.assertions),
                            f"{r.wall_s:.1f}" if r else "", r.detail if r else "", spec.folder])

    write_whole(path, write)


def write_junit(campaign: Campaign, records: dict[str, RunRecord], path: Path) -> None:
    suites = []
    for spec, r in rows(campaign, records):
        name = f"{spec.run_id} " + ", ".join(f"{k}={_cell(v)}" for k, v in spec.variation.items())
        if r is None:  # not run (a Ctrl-C): a skipped case, so CI shows what is missing
            outcomes = [Outcome("run", False, "not run: the campaign was interrupted", judged=False)]
        else:
            outcomes = [Outcome(**o) for o in r.outcomes]
        error = f"{r.detail}\n{r.log_tail}" if r is not None and r.status == ERROR else ""
        suites.append(junit_suite(name.strip(), f"{campaign.file.stem}.{spec.run_id}", outcomes, error))
    write_whole(path, lambda part: write_junit_suites(suites, part))


def plot(campaign: Campaign, records: dict[str, RunRecord], path: Path) -> Path:
    """One panel per varied key; each run a point, green if it passed, red if not. A key with
    values that are not numbers (a fault list) gets one position per distinct value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = campaign.keys or ["run"]
    fig, axes = plt.subplots(1, len(keys), figsize=(4.2 * len(keys), 3.6), squeeze=False)
    done = [(s, r) for s, r in rows(campaign, records) if r is not None]
    for ax, key in zip(axes[0], keys):
        # A run of a `runs:` list without this key ran the scenario's own value: "as written".
        values = [s.variation.get(key, AS_WRITTEN) if key != "run" else s.index for s, _ in done]
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
        labels = [] if numeric else list(dict.fromkeys(_cell(v) for v in values))
        x = [float(v) if numeric else labels.index(_cell(v)) for v in values]
        y = [_value(r, campaign.figure) for _, r in done]
        for passed, colour, marker in ((True, "tab:green", "o"), (False, "tab:red", "x")):
            pts = [(xi, yi) for xi, yi, (_, r) in zip(x, y, done) if (r.status == PASS) == passed]
            if pts:
                ax.scatter(*zip(*pts), c=colour, marker=marker, label="pass" if passed else "fail or error")
        if labels:
            ax.set_xticks(range(len(labels)), [lb if len(lb) < 24 else lb[:21] + "..." for lb in labels],
                          rotation=20, fontsize=7)
        ax.set_xlabel(key)
        ax.set_ylabel(f"{campaign.figure} (deciding value)")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"{campaign.name}: {sum(r.status == PASS for _, r in done)} of {len(campaign.runs)} runs passed")
    fig.tight_layout()
    write_whole(path, lambda part: fig.savefig(part, dpi=110))
    plt.close(fig)
    return path


__all__ = ["write_csv", "write_junit", "plot"]
