"""report.html: one self-contained page per run folder, to open after a run:
what ran (config, model, coupling, solver, machine), the verdict of a
scenario, the deadline summary with its histograms, the solver and CAN
tables, and the plots. Images are inline (PNG as data URIs, histograms as
SVG): the page needs no network and no other file."""

from __future__ import annotations

import base64
import html
import json
import math
import re
from pathlib import Path

from ..common.run_folder import RunFolderError, load_report, load_trace, simulator_folder, write_whole

STYLE = """
body { font-family: sans-serif; margin: 2em auto; max-width: 70em; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: left; vertical-align: top; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
.PASS, .OK { color: #176b2c; font-weight: bold; } .FAIL { color: #b00020; font-weight: bold; }
.WARN, .reported { color: #8a5a00; font-weight: bold; }
.verdict { font-size: 1.4em; padding: 0.3em 0.8em; border: 2px solid; display: inline-block; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
figure { margin: 0; } figcaption { font-size: 0.85em; color: #555; }
"""

# The plots the tools write into a run folder, in the order the page shows them, with what they show.
PLOTS = {"scenario.png": "the scenario: bus signals and the ECU's internals over simulated time",
         "engine_pressure.png": "cylinder pressure against crank angle",
         "engine_pv.png": "cylinder 1's p-V diagram",
         "engine_map_torque.png": "MAP and brake torque over the last two engine cycles",
         "outputs.png": "the partitions' outputs over simulated time",
         "timing.png": "each worker's step timing"}


def _e(value: object) -> str:
    return html.escape(str(value))


def _table(head: list[str] | None, rows: list[list[object]], numeric_from: int | None = None) -> str:
    """Rows as an HTML table; numbers from column `numeric_from` on align right (None: no such columns)."""
    out = ["<table>" + ("<tr>" + "".join(f"<th>{_e(h)}</th>" for h in head) + "</tr>" if head else "")]
    for row in rows:
        cells = []
        for i, v in enumerate(row):
            numeric = numeric_from is not None and i >= numeric_from and isinstance(v, (int, float))
            klass = ' class="n"' if numeric else ""
            text = (f"{v:.0f}" if v.is_integer() else f"{v:.4g}") if isinstance(v, float) else _e(v)
            if v in ("PASS", "FAIL", "WARN", "OK", "reported"):
                klass = f' class="{v}"'
            cells.append(f"<td{klass}>{text}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    return "\n".join(out) + "</table>"


def _us(ns: float) -> float:
    return ns / 1e3


def histogram_svg(stats: dict, label: str) -> str:
    """A timing histogram (its log-spaced bins [lo, hi, count] in ns) as an
    SVG bar chart on log-log axes, microseconds along the bottom."""
    bins = [b for b in stats.get("histogram_bins_lo_hi_count", []) if b[2] > 0]
    if not bins:
        return ""
    w, h, pad = 420.0, 110.0, 22.0
    lo, hi = math.log10(max(bins[0][0], 1)), math.log10(max(bins[-1][1], 2))
    span = max(hi - lo, 1e-9)
    top = math.log10(max(b[2] for b in bins) + 1)
    x = lambda ns: pad + (math.log10(max(ns, 1)) - lo) / span * (w - 2 * pad)  # noqa: E731
    bars = []
    for b_lo, b_hi, count in bins:
        bh = math.log10(count + 1) / top * (h - 2 * pad)
        bars.append(f'<rect x="{x(b_lo):.1f}" y="{h - pad - bh:.1f}" width="{max(x(b_hi) - x(b_lo), 1.0):.1f}" '
                    f'height="{bh:.1f}" fill="#3a6ea5"><title>{_us(b_lo):.1f}-{_us(b_hi):.1f} us: '
                    f'{count}</title></rect>')
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0f}" height="{h:.0f}" role="img" '
            f'aria-label="{_e(label)} histogram">'
            f'<text x="{pad}" y="14" font-size="11">{_e(label)} (count, log scale)</text>'
            + "".join(bars)
            + f'<line x1="{pad}" y1="{h - pad}" x2="{w - pad}" y2="{h - pad}" stroke="#555"/>'
            f'<text x="{pad}" y="{h - 6}" font-size="10">{_us(bins[0][0]):.1f} us</text>'
            f'<text x="{w - pad}" y="{h - 6}" font-size="10" text-anchor="end">{_us(bins[-1][1]):.1f} us</text>'
            "</svg>")


def _run_section(report: dict) -> str:
    model = report.get("model", {})
    solvers = sorted({f"{p['solver']} (step {p['solver_step_s']:g} s)" for p in report.get("partitions", [])})
    rows = [["config", report.get("config")],
            ["model", f"{model.get('name')} ({model.get('layout')}), parameters {model.get('parameters')}"],
            ["partitions", ", ".join(p["name"] for p in report.get("partitions", []))],
            ["coupling", f"{report.get('coupling')}, input hold {report.get('input_hold')}"],
            ["solver", "; ".join(solvers)],
            ["mode", f"{report.get('mode')}" + (f" x{report.get('realtime_factor')}, pacing "
                                                f"{report.get('pacing', {}).get('mode')}"
                                                if report.get("mode") == "realtime" else "")],
            ["communication step", f"{report.get('communication_step_s', 0) * 1e6:g} us"],
            ["simulated", f"{report.get('sim_time_s')} s in {report.get('wall_time_s', 0):.3f} s wall, "
                          f"{report.get('steps_done')} of {report.get('steps_planned')} steps"],
            ["end", report.get("end") + (f" ({report['end_reason']})" if report.get("end_reason") else "")]]
    m = report.get("machine", {})
    rows += [["machine", f"{m.get('cpu_model')}, {m.get('online_cpus')} CPUs online, kernel "
                         f"{m.get('kernel_release')}{' (PREEMPT_RT)' if m.get('preempt_rt') else ''}"],
             ["isolated CPUs", m.get("isolated_cpus") or "none"]]
    out = "<h2>The run</h2>" + _table(None, rows)
    checks = [[c["item"], c["status"], c["detail"]] for c in m.get("host_check", [])]
    if checks:
        out += "<h3>Host check</h3>" + _table(["item", "status", "detail"], checks)
    for warning in report.get("warnings", []):
        out += f"<p class=\"WARN\">warning: {_e(warning)}</p>"
    return out


def _verdict_section(verdict: dict) -> str:
    # Not judged (timing under an emulator): reported, whatever its figure says.
    rows = [[o["name"], ("PASS" if o["passed"] else "FAIL") if o.get("judged", True) else "reported",
             o["detail"], "" if o.get("value") is None or math.isnan(o["value"]) else o["value"]]
            for o in verdict["outcomes"]]
    return "<h2>Verdict</h2>" + _table(["assertion", "result", "detail", "deciding value"], rows, numeric_from=3)


def _deadline_section(report: dict) -> str:
    realtime = report.get("mode") == "realtime"
    if realtime:
        period_us = report["communication_step_s"] / report["realtime_factor"] * 1e6
        pacing = f"period {period_us:.1f} us, overrun policy {report.get('overrun_policy')}"
    else:
        pacing = "not real time: no releases, hence no deadlines; execution only"
    out = ["<h2>Deadlines</h2>", f"<p>{_e(pacing)}</p>"]
    kinds = ("wake_latency", "execution", "turnaround") if realtime else ("execution",)
    rows = []
    for n, w in enumerate(report.get("workers", [])):
        for kind in kinds:
            s = w[kind]
            if s.get("count", 0):
                rows.append([f"worker {n} ({', '.join(w['partitions'])}), CPU {w['core']}, {w['policy']}",
                             kind.replace("_", " "), _us(s["min_ns"]), _us(s["mean_ns"]), _us(s["p50_ns"]),
                             _us(s["p99_ns"]), _us(s["p999_ns"]), _us(s["max_ns"]),
                             w["overruns"] if realtime else ""])
    out.append(_table(["worker", "[us]", "min", "mean", "p50", "p99", "p99.9", "max", "overruns"], rows,
                      numeric_from=2))
    for n, w in enumerate(report.get("workers", [])):
        out.append("<p>" + "".join(histogram_svg(w[k], f"worker {n} {k.replace('_', ' ')}") for k in kinds)
                   + "</p>")
    log = report.get("logging")
    if log:
        out.append(f"<p>LCM log {_e(log['url'])}: {log['dropped']} records dropped by full rings.</p>")
    return "\n".join(out)


def _solver_section(report: dict) -> str:
    rows = []
    for p in report.get("partitions", []):
        s = p.get("solver_stats", {})
        rows.append([p["name"], p["solver"], p.get("states"), s.get("steps"), s.get("rhs_evaluations"),
                     s.get("jacobian_evaluations"), s.get("events_located"), s.get("restarts"),
                     s.get("error_test_failures"), s.get("convergence_failures"), s.get("min_step_s"),
                     s.get("max_step_s")])
    return "<h2>Solvers</h2>" + _table(["partition", "solver", "states", "steps", "f evaluations", "Jacobians",
                                        "events", "restarts", "error test fails", "convergence fails",
                                        "min step [s]", "max step [s]"], rows, numeric_from=2)


def _can_section(report: dict) -> str:
    can = report.get("can")
    if not can:
        return ""
    tx = [[f["frame"], f["id"], f["cycle_ms"], f["sent"], f["failed"] + f.get("queue_full", 0), f["clamped"],
           _us(f["latency"]["p99_ns"]) if f.get("latency", {}).get("count") else ""] for f in can["transmit"]]
    rx = [[f["frame"], f["id"], f["cycle_ms"], f["accepted"], f["timeouts"], f["bad_checksum"], f["counter_jumps"],
           f["wrong_length"], f["out_of_range"], f["failsafe_entries"], f["first_fault"]] for f in can["receive"]]
    faults = [[f["fault"], f["target"], f["at_s"], "" if f.get("until_s") is None else f["until_s"], f["applied"],
               "" if f.get("first_s") is None or f["first_s"] < 0 else f["first_s"],
               "" if f.get("last_s") is None or f["last_s"] < 0 else f["last_s"]] for f in can.get("faults", [])]
    bus = can.get("bus", {})
    return (f"<h2>CAN on {_e(can['interface'])}</h2><h3>Sent by the simulator</h3>"
            + _table(["frame", "id", "cycle [ms]", "sent", "failed", "clamped", "latency p99 [us]"], tx, 2)
            + "<h3>Received by the simulator</h3>"
            + _table(["frame", "id", "cycle [ms]", "accepted", "timeouts", "bad checksum", "counter jumps",
                      "wrong length", "out of range", "fail-safe entries", "first fault"], rx, 2)
            + ("<h3>Inserted faults</h3>" + _table(["fault", "target", "from [s]", "until [s]", "applied",
                                                     "first [s]", "last [s]"], faults, 2) if faults else "")
            + "<p>bus: " + ", ".join(f"{_e(k.replace('_', ' '))} {v}" for k, v in bus.items()) + "</p>")


def _natural(path: Path) -> list[int | str]:
    """outputs-2.png before outputs-10.png."""
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", path.name)]


def _plots_section(folders: list[Path]) -> str:
    """Every PNG in the folders, each name once (the first folder's first): those of PLOTS in its
    order, then the others (a large run's pages, an lcm-plot, a plot -o NAME.png) by name."""
    found: dict[str, Path] = {}
    for folder in folders:
        for path in sorted(folder.glob("*.png"), key=_natural):
            found.setdefault(path.name, path)
    figures = []
    for name in [n for n in PLOTS if n in found] + [n for n in found if n not in PLOTS]:
        caption = PLOTS.get(name, "a plot in this folder")
        data = base64.b64encode(found[name].read_bytes()).decode("ascii")
        figures.append(f'<figure><img alt="{_e(caption)}" src="data:image/png;base64,{data}">'
                       f"<figcaption>{_e(name)}: {_e(caption)}</figcaption></figure>")
    return "<h2>Plots</h2>" + ("\n".join(figures) if figures else "<p>none in this folder</p>")


def write_report_page(folder: Path, plots: bool = True) -> Path:
    """Writes `folder`/report.html (a hilsim run folder or a scenario folder).
    With `plots`, the engine plots are drawn first when the folder lacks them
    and the run holds two engine cycles."""
    sim = simulator_folder(folder)
    report = load_report(sim)
    verdict_path = folder / "verdict.json"
    verdict = json.loads(verdict_path.read_text()) if verdict_path.is_file() else None
    notes = []
    if plots and report.get("model", {}).get("name") == "engine" and not (folder / "engine_pv.png").is_file():
        from ..plots.engine import plot_engine

        try:
            plot_engine(load_trace(sim), folder)
        except (RunFolderError, KeyError) as e:
            notes.append(f"no engine plots: {e}")
    name = verdict["scenario"] if verdict else Path(report.get("config", "run")).stem
    outcome = ("PASS" if verdict["passed"] else "FAIL") if verdict else report.get("end", "")
    title = f"hilsim run: {name}: {outcome}"
    body = [f"<h1>{_e(title)}</h1>"]
    if verdict:
        body.append(f'<p>Verdict: <span class="verdict {outcome}">{outcome}</span> scenario '
                    f"{_e(verdict['file'])}</p>")
    body.append(_run_section(report))
    if verdict:
        body.append(_verdict_section(verdict))
    body += [_deadline_section(report), _solver_section(report), _can_section(report),
             _plots_section([folder, sim])]
    body += [f"<p>{_e(n)}</p>" for n in notes]
    page = (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{_e(title)}</title>'
            f"<style>{STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")
    return write_whole(folder / "report.html", lambda part: part.write_text(page, encoding="utf-8"))
