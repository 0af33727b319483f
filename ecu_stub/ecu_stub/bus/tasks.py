"""The tasks of a bus node: on a drift-free period or on each HIL_Tick, at SCHED_FIFO where
permitted."""

from __future__ import annotations

import os
import time
from collections.abc import Callable

from .lockstep import TickClock


def raise_to_fifo(priority: int) -> str:
    """SCHED_FIFO for this process (where the simulator's workers share its
    CPUs, the ECU must not starve behind them); says what it got."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        return f"running at SCHED_FIFO {priority}"
    except PermissionError:
        return f"no permission for SCHED_FIFO {priority}: staying at SCHED_OTHER"


def run_on_ticks(tasks: list[Callable[[float], None]], ticks: TickClock, done: Callable[[], bool]) -> int:
    """Lock-step: runs the tasks once per HIL_Tick, until `done()`. Returns the ticks answered."""
    while not done():
        if ticks.wait(0.1):
            now = time.monotonic()
            for task in tasks:
                task(now)
    return ticks.ticks


def run_periodic(tasks: list[Callable[[float], None]], period_s: float, done: Callable[[], bool]) -> int:
    """Runs the tasks every `period_s` (wall) on absolute deadlines, so the
    period never drifts; a late task runs at once and the schedule stays.
    Returns how many periods started late by more than one period."""
    start = time.monotonic()
    n, late = 0, 0
    while not done():
        now = time.monotonic()
        for task in tasks:
            task(now)
        n += 1
        wait = start + n * period_s - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        elif -wait > period_s:
            late += 1
    return late
