"""The verdict of a run: the run itself (the simulator completed, the ECU's watchdog never tripped
while it ran) and each of the scenario's assertions."""

from __future__ import annotations

import math

from .outcome import Outcome
from .result import RunResult


def judge(r: RunResult, with_ecu: bool, emulated: bool = False) -> list[Outcome]:
    """Every assertion, plus the run itself: the simulator must complete and
    (with the stub) the ECU's watchdog must never trip while it runs. Under
    a guest (tools/vcan_guest.sh) deadline figures say nothing about the
    machine, so they are reported, not judged."""
    out: list[Outcome] = []
    rep = r.report
    ended = rep["end"] if rep else "no report"
    sim_ok = r.simulator_rc == 0 and rep is not None and rep["end"] == "completed"
    out.append(Outcome("simulator run", sim_ok,
                       f"completed {rep['steps_done']} steps" if sim_ok else
                       f"simulator ended early: exit code {r.simulator_rc}, {ended}"
                       + (f" ({rep['end_reason']})" if rep and rep.get("end_reason") else "")
                       + (f" at t = {rep['sim_time_s']:.3f} s" if rep else ""),
                       value=float(rep["steps_done"]) if rep else math.nan))
    if with_ecu:
        # The trip when a completed simulator's frames stop at its end is
        # the plan; any other trip means the engine frames went missing.
        t_end = r.recording.rows[-1][0] if r.recording.rows else 0.0
        early = [t for t in r.watchdog_trips_s if not (sim_ok and t >= t_end - 0.02)]
        out.append(Outcome("ECU watchdog", not early, "never tripped during the run" if not early else
                           f"tripped at t = {early[0]:.3f} s: no engine frames, safe state", value=len(early)))
    t = r.recording.column("t") if r.recording.rows else []
    for a in r.scenario.assertions:
        o = a.judge(r.recording, r.report, t)
        if emulated and a.timing:
            o.judged = False
            o.detail += "; not judged: a guest machine (--emulated), timing says nothing about real time"
        out.append(o)
    return out
