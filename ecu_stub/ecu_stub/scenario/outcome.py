"""An assertion's (or the run's own) outcome: what the verdict, JUnit and a campaign's table read."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class Outcome:
    name: str
    passed: bool
    detail: str
    judged: bool = True  # False: reported only (timing under an emulator)
    # The figure that decided it, in the signal's unit: the value nearest its band's edge (within),
    # the highest in the window (reaches), the overrun fraction, the seconds until a DTC set, the
    # number of codes set or frames at fail-safe, the steps completed; NaN where there was none.
    value: float = math.nan
