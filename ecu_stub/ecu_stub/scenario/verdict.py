"""A run's verdict as files: the table (verdict.txt and the terminal), JUnit XML, verdict.json."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from .outcome import Outcome
from .result import RunResult


def verdict_table(r: RunResult) -> str:
    width = max(len(o.name) for o in r.outcomes)
    lines = [f"Scenario: {r.scenario.name} ({r.scenario.file})"]
    lines += [f"  {'SKIP' if not o.judged else 'PASS' if o.passed else 'FAIL'}  {o.name:<{width}}  {o.detail}"
              for o in r.outcomes]
    judged = [o for o in r.outcomes if o.judged]
    n_fail = sum(not o.passed for o in judged)
    skipped = len(r.outcomes) - len(judged)
    lines.append(f"Verdict: {'PASS' if not n_fail else 'FAIL'} ({len(judged) - n_fail} of {len(judged)} passed"
                 + (f", {skipped} not judged)" if skipped else ")"))
    return "\n".join(lines)


def junit_suite(name: str, classname: str, outcomes: list[Outcome], error: str = "") -> str:
    """One <testsuite>: a test case per outcome; `error` (a run that gave no verdict) as one erroring case."""
    failures = sum(o.judged and not o.passed for o in outcomes)
    skipped = sum(not o.judged for o in outcomes)
    cases = []
    for o in outcomes:
        body = (f"<skipped message={quoteattr(o.detail)}/>" if not o.judged else "" if o.passed
                else f"<failure message={quoteattr(o.detail)}>{escape(o.detail)}</failure>")
        cases.append(f'    <testcase classname={quoteattr(classname)} name={quoteattr(o.name)}>'
                     f"{body}<system-out>{escape(o.detail)}</system-out></testcase>")
    if error:
        cases.append(f'    <testcase classname={quoteattr(classname)} name="run">'
                     f"<error message={quoteattr(error.splitlines()[0] if error else '')}>{escape(error)}</error></testcase>")
    return (f'  <testsuite name={quoteattr(name)} tests="{len(cases)}" failures="{failures}" '
            f'errors="{int(bool(error))}" skipped="{skipped}">\n' + "\n".join(cases) + "\n  </testsuite>")


def write_junit_suites(suites: list[str], path: Path) -> None:
    path.write_text('<?xml version="1.0" encoding="UTF-8"?>\n<testsuites>\n' + "\n".join(suites) + "\n</testsuites>\n")


def write_junit(r: RunResult, path: Path) -> None:
    write_junit_suites([junit_suite(r.scenario.name, r.scenario.file.stem, r.outcomes)], path)


def write_verdict_json(r: RunResult, path: Path) -> None:
    """The verdict for programs (a campaign reads it): each outcome with its deciding value."""
    path.write_text(json.dumps({"scenario": r.scenario.name, "file": str(r.scenario.file), "passed": r.passed,
                                "outcomes": [asdict(o) for o in r.outcomes]}, indent=1) + "\n")
