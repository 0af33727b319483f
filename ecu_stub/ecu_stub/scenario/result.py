"""What a scenario run leaves to judge: the recording, the simulator's report and exit, the ECU's
log and watchdog trips, the bus frames; and, once judged, the outcomes."""

from __future__ import annotations

from dataclasses import dataclass, field

import can

from ..bus.recording import Recording
from .outcome import Outcome
from .schema import Scenario


@dataclass
class RunResult:
    scenario: Scenario
    recording: Recording
    report: dict | None
    simulator_rc: int
    ecu_log: list[str]
    watchdog_trips_s: list[float]  # simulated time of each trip
    outcomes: list[Outcome] = field(default_factory=list)
    timed_out: bool = False  # the simulator was killed at the runner's timeout_s
    frames: list[can.Message] = field(default_factory=list)  # the bus as the recorder received it

    @property
    def passed(self) -> bool:
        return all(o.passed or not o.judged for o in self.outcomes)
