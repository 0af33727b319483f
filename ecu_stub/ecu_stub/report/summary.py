"""The deadline summary of a run, as a readable table."""

from __future__ import annotations


def _us(ns: float) -> str:
    return f"{ns / 1000.0:9.1f}"


def deadline_table(report: dict) -> str:
    """Per worker: wake latency, execution and turnaround in microseconds. As
    fast as possible there are no releases, hence no deadlines: only execution,
    as hilsim's own summary shows it."""
    realtime = report["mode"] == "realtime"
    period_us = report["communication_step_s"] / report["realtime_factor"] * 1e6
    lines = [
        f"{report['config']}: {report['end']}, {report['steps_done']} steps, {report['mode']}, "
        + (f"period {period_us:.1f} us, overrun policy {report['overrun_policy']}" if realtime
           else "as fast as possible: no deadlines")
    ]
    for n, w in enumerate(report["workers"]):
        lines.append(
            f"worker {n} ({', '.join(w['partitions'])}): {w['policy']} on CPU {w['core']}"
        )
        lines.append(f"  {'[us]':<14}{'min':>9}{'mean':>9}{'p50':>9}{'p99':>9}{'p99.9':>9}{'max':>9}")
        for label in ("wake_latency", "execution", "turnaround") if realtime else ("execution",):
            s = w[label]
            if s["count"] == 0:
                continue
            lines.append(
                f"  {label.replace('_', ' '):<14}{_us(s['min_ns'])}{_us(s['mean_ns'])}{_us(s['p50_ns'])}"
                f"{_us(s['p99_ns'])}{_us(s['p999_ns'])}{_us(s['max_ns'])}"
            )
        if realtime:
            lines.append(
                f"  overruns: {w['overruns']} (longest run {w['longest_overrun_run']}, "
                f"{w['skipped_releases']} releases skipped)"
            )
    if "logging" in report:
        log = report["logging"]
        dropped = {c["channel"]: c["dropped"] for c in log["channels"] if c["dropped"]}
        lines.append(f"LCM log on {log['url']}: {log['dropped']} records dropped by full rings"
                     + (" (" + ", ".join(f"{k} {v}" for k, v in dropped.items()) + ")" if dropped else ""))
    return "\n".join(lines)
