"""A scenario's assertions, one class per kind, each named by its key in the file (`within:`,
`reaches:`, ...): each reads its own keys from the file and judges itself on the run's
recording and the simulator's report. KINDS lists them in the order the file's error names them."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from ..bus.recording import Recording
from ..common.suggest import no_such
from ..common.yaml_file import Node
from ..ecu.dtcs import CODES, cylinders_text, signal_name
from .outcome import Outcome


def _window(n: Node) -> tuple[float, float]:
    window = (n.number("from_s", lo=0), n.number("to_s", lo=0))
    if window[1] <= window[0]:
        raise n.fail("to_s", "must be after from_s")
    return window


def _code(n: Node, key: str, name: object) -> str:
    if name not in CODES:
        raise n.fail(key, no_such("DTC", name, CODES) + f" (the codes: {', '.join(CODES)})")
    return str(name)


@dataclass(frozen=True)
class Assertion:
    """One `assertions:` item. `judge` gets the recording, the simulator's report (None where it
    wrote none) and the recording's times."""

    name: str
    kind: ClassVar[str]
    keys: ClassVar[frozenset[str]]  # besides name and the kind's own key
    timing: ClassVar[bool] = False  # a deadline figure: reported, not judged, in a guest (--emulated)

    @classmethod
    def parse(cls, n: Node, name: str, signals: set[str]) -> Assertion:
        raise NotImplementedError

    def judge(self, rec: Recording, report: dict | None, t: list[float]) -> Outcome:
        raise NotImplementedError


@dataclass(frozen=True)
class _OnSignal(Assertion):
    """A bus signal over a window of simulated time."""

    signal: str
    from_s: float
    to_s: float
    keys: ClassVar[frozenset[str]] = frozenset({"signal", "from_s", "to_s"})

    @staticmethod
    def signal_of(n: Node, signals: set[str]) -> str:
        signal = n.string("signal")
        if signal not in signals:
            raise n.fail("signal", no_such("signal", signal, sorted(signals), " in the DBC's frames"))
        return signal

    def judge(self, rec: Recording, report: dict | None, t: list[float]) -> Outcome:
        if self.signal not in rec.columns:
            return Outcome(self.name, False, f"no {self.signal} on the bus (no engine frames recorded)")
        window = [(ti, v) for ti, v in zip(t, rec.column(self.signal)) if self.from_s <= ti <= self.to_s]
        if not window:
            return Outcome(self.name, False, f"no samples between {self.from_s} s and {self.to_s} s (the run ended at "
                           f"{t[-1] if t else 0:.3f} s)")
        return self.judge_window(window)

    def judge_window(self, window: list[tuple[float, float]]) -> Outcome:
        raise NotImplementedError


@dataclass(frozen=True)
class Within(_OnSignal):
    low: float = 0.0
    high: float = 0.0
    kind: ClassVar[str] = "within"

    @classmethod
    def parse(cls, n: Node, name: str, signals: set[str]) -> Within:
        signal = cls.signal_of(n, signals)
        window = _window(n)
        band = n.get("within")
        if not (isinstance(band, list) and len(band) == 2 and all(isinstance(x, (int, float)) for x in band)
                and band[0] <= band[1]):
            raise n.fail("within", "expected [low, high] with low <= high (equal: an exact value)")
        return cls(name, signal, *window, float(band[0]), float(band[1]))

    def judge_window(self, window: list[tuple[float, float]]) -> Outcome:
        # Nearest the band's edge (or farthest outside it), whichever edge that is.
        worst = max(window, key=lambda p: max(self.low - p[1], p[1] - self.high))
        outside = [(ti, v) for ti, v in window if not self.low <= v <= self.high]
        band = f"[{self.low:g}, {self.high:g}]"
        if not outside:
            return Outcome(self.name, True, f"{self.signal} in {band} from {self.from_s:g} to {self.to_s:g} s "
                                            f"(min {min(v for _, v in window):.4g}, max {max(v for _, v in window):.4g})",
                           value=worst[1])
        return Outcome(self.name, False, f"{self.signal} left {band} at t = {outside[0][0]:.3f} s "
                                         f"({outside[0][1]:.4g}); worst {worst[1]:.4g} at {worst[0]:.3f} s",
                       value=worst[1])


@dataclass(frozen=True)
class Reaches(_OnSignal):
    value: float = 0.0
    kind: ClassVar[str] = "reaches"

    @classmethod
    def parse(cls, n: Node, name: str, signals: set[str]) -> Reaches:
        signal = cls.signal_of(n, signals)
        return cls(name, signal, *_window(n), n.number("reaches"))

    def judge_window(self, window: list[tuple[float, float]]) -> Outcome:
        best = max(window, key=lambda p: p[1])
        reached = next(((ti, v) for ti, v in window if v >= self.value), None)
        if reached:
            return Outcome(self.name, True, f"{self.signal} reached {self.value:g} at t = {reached[0]:.3f} s "
                                            f"(by {self.to_s:g} s)", value=best[1])
        return Outcome(self.name, False, f"{self.signal} did not reach {self.value:g} by {self.to_s:g} s (highest "
                                         f"{best[1]:.4g} at {best[0]:.3f} s)", value=best[1])


@dataclass(frozen=True)
class OverrunsBelow(Assertion):
    max_fraction: float
    kind: ClassVar[str] = "overruns_below"
    keys: ClassVar[frozenset[str]] = frozenset()
    timing: ClassVar[bool] = True

    @classmethod
    def parse(cls, n: Node, name: str, signals: set[str]) -> OverrunsBelow:
        return cls(name, n.number("overruns_below", lo=0, hi=1))

    def judge(self, rec: Recording, report: dict | None, t: list[float]) -> Outcome:
        if not report:
            return Outcome(self.name, False, "no simulator report")
        overruns = sum(w["overruns"] for w in report["workers"])
        steps = max(report["steps_done"], 1) * len(report["workers"])
        fraction = overruns / steps
        return Outcome(self.name, fraction <= self.max_fraction,
                       f"{overruns} overruns in {steps} worker steps ({fraction:.2%}, limit {self.max_fraction:.2%})",
                       value=fraction)


@dataclass(frozen=True)
class NoFailsafe(Assertion):
    kind: ClassVar[str] = "no_failsafe"
    keys: ClassVar[frozenset[str]] = frozenset()

    @classmethod
    def parse(cls, n: Node, name: str, signals: set[str]) -> NoFailsafe:
        if n.get("no_failsafe") is not True:
            raise n.fail("no_failsafe", "expected true")
        return cls(name)

    def judge(self, rec: Recording, report: dict | None, t: list[float]) -> Outcome:
        if not report or "can" not in report:
            return Outcome(self.name, False, "no CAN section in the simulator report")
        bad = [f"{rx['frame']} {rx['first_fault']} at t = {rx['first_failsafe_s']:.3f} s"
               for rx in report["can"]["receive"] if rx["failsafe_entries"] > 0]
        return Outcome(self.name, not bad, "no command went to its fail-safe" if not bad
                       else "fail-safe engaged: " + "; ".join(bad), value=len(bad))


class _DtcRows:
    """ECU_Diag as recorded: a code is set from the first row with its bit (latched). Rows after
    the first at the run's last time were recorded after the engine frames stopped (a paced ECU
    runs on its clock a while after the simulator's end): what the ECU saw then is the end, not a
    fault."""

    def __init__(self, rec: Recording, t: list[float]) -> None:
        self.rec, self.t = rec, t[:t.index(t[-1]) + 1] if t else t
        self.seen = [ti for ti, v in zip(self.t, rec.column("DtcCount")) if not math.isnan(v)] if rec.rows else []

    def set_at(self, code: str) -> tuple[float, float] | None:
        """(time, MisfireCylinders) of the first row with the code's bit."""
        rec = self.rec
        return next(((ti, m) for ti, v, m in zip(self.t, rec.column(signal_name(code)), rec.column("MisfireCylinders"))
                     if v >= 0.5), None)

    @staticmethod
    def said(code: str, at: tuple[float, float]) -> str:
        cyl = f" (cylinders {cylinders_text(int(at[1]))})" if code == "MISFIRE" else ""
        return f"{code} set at t = {at[0]:.3f} s{cyl}"


NO_DIAG = "no ECU_Diag frame recorded (the stub ECU, or a controller that sends it)"


@dataclass(frozen=True)
class DtcSet(Assertion):
    """`dtc: CODE`: set within `set_within_s` of `from_s` (to_s = from_s + set_within_s)."""

    code: str
    from_s: float
    to_s: float
    kind: ClassVar[str] = "dtc"
    keys: ClassVar[frozenset[str]] = frozenset({"from_s", "set_within_s"})

    @classmethod
    def parse(cls, n: Node, name: str, signals: set[str]) -> DtcSet:
        code = _code(n, "dtc", n.get("dtc"))
        from_s = n.number("from_s", lo=0)
        return cls(name, code, from_s, from_s + n.number("set_within_s", lo=0))

    def judge(self, rec: Recording, report: dict | None, t: list[float]) -> Outcome:
        rows = _DtcRows(rec, t)
        if not rows.seen:
            return Outcome(self.name, False, NO_DIAG)
        at = rows.set_at(self.code)
        if at is None:
            return Outcome(self.name, False, f"{self.code} not set (ECU_Diag recorded to t = {rows.seen[-1]:.3f} s)")
        if at[0] < self.from_s:
            return Outcome(self.name, False, f"{rows.said(self.code, at)}, before {self.from_s:g} s")
        return Outcome(self.name, at[0] <= self.to_s, f"{rows.said(self.code, at)}, {at[0] - self.from_s:.3f} s after "
                                                      f"{self.from_s:g} s (limit {self.to_s - self.from_s:g} s)",
                       value=at[0] - self.from_s)


@dataclass(frozen=True)
class DtcNotSet(Assertion):
    """`dtc_not_set: any` or a list of codes: none of them set from `from_s` to `to_s`."""

    codes: tuple[str, ...]
    from_s: float
    to_s: float
    kind: ClassVar[str] = "dtc_not_set"
    keys: ClassVar[frozenset[str]] = frozenset({"from_s", "to_s"})

    @classmethod
    def parse(cls, n: Node, name: str, signals: set[str]) -> DtcNotSet:
        which = n.get("dtc_not_set")
        if which == "any":
            codes = CODES
        elif isinstance(which, list) and which:
            codes = tuple(_code(n, "dtc_not_set", c) for c in which)
        else:
            raise n.fail("dtc_not_set", f"expected any or a list of DTCs, got {which!r}")
        return cls(name, codes, *_window(n))

    def judge(self, rec: Recording, report: dict | None, t: list[float]) -> Outcome:
        rows = _DtcRows(rec, t)
        if not rows.seen:
            return Outcome(self.name, False, NO_DIAG)
        if not any(self.from_s <= ti <= self.to_s for ti in rows.seen):
            return Outcome(self.name, False, f"no ECU_Diag frame recorded between {self.from_s:g} s and {self.to_s:g} s")
        found = sorted(((code, at) for code in self.codes if (at := rows.set_at(code)) is not None and at[0] <= self.to_s),
                       key=lambda found: found[1][0])
        which = "any DTC" if self.codes == CODES else ", ".join(self.codes)
        if not found:
            return Outcome(self.name, True, f"not set from {self.from_s:g} to {self.to_s:g} s: {which}", value=0)
        return Outcome(self.name, False, "; ".join(rows.said(code, at) for code, at in found), value=len(found))


KINDS: tuple[type[Assertion], ...] = (Within, Reaches, OverrunsBelow, NoFailsafe, DtcSet, DtcNotSet)


def parse_assertion(n: Node, signals: set[str]) -> Assertion:
    """One `assertions:` item: exactly one kind's key, and only that kind's other keys."""
    name = n.string("name")
    kinds = [k for k in KINDS if k.kind in n.values]
    if len(kinds) != 1:
        raise n.fail(None, f"expected exactly one of: {', '.join(k.kind for k in KINDS)}")
    kind = kinds[0]
    n.check_keys({"name", kind.kind, *kind.keys})
    return kind.parse(n, name, signals)
