"""Did-you-mean, the same for every name the package looks up (keys, signals, codes, columns)."""

from __future__ import annotations

import difflib
from collections.abc import Collection, Sequence


def did_you_mean(name: object, choices: Collection[str], n: int = 1) -> str:
    """"; did you mean 'x'?" (or "'x', 'y' or 'z'" for n > 1) when a choice is close, else ""."""
    close = [f"'{c}'" for c in difflib.get_close_matches(str(name), list(choices), n=n)]
    if not close:
        return ""
    return "; did you mean " + (close[0] if len(close) == 1 else ", ".join(close[:-1]) + " or " + close[-1]) + "?"


def no_such(what: str, name: object, choices: Collection[str], where: str = "") -> str:
    """"no signal 'x' in the DBC's frames; did you mean 'y'?"."""
    return f"no {what} '{name}'{where}" + did_you_mean(name, choices)


def nearest_of_many(name: object, choices: Sequence[str], what: str, form: str) -> str:
    """The nearest few of a long list ("; did you mean 'x', 'y' or 'z'?"), else how its names are
    formed with the first for an example (" (its 412 columns are named PARTITION/PORT, e.g. 'a/b')"):
    never the whole list, which for a large model is hundreds of names on one line."""
    if not choices:
        return f" (there are no {what})"
    return did_you_mean(name, choices, n=3) or f" (its {len(choices)} {what} are named {form}, e.g. '{choices[0]}')"
