"""`executive.clock`: the TSC where the CPU keeps it at a constant rate (auto), CLOCK_MONOTONIC on
request; the clock, its rate and its drift from CLOCK_MONOTONIC in the summary and report.json; the
outputs the same whichever clock times the steps."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ENGINE = ROOT / "configs/engine_2500rpm.yaml"


def tsc_usable() -> bool:
    flags = next((line for line in Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("flags")), "")
    return {"constant_tsc", "nonstop_tsc"} <= set(flags.split(":", 1)[-1].split())


def run(hilsim: Path, out: Path, *args: str, mode: str = "afap") -> subprocess.CompletedProcess[str]:
    return subprocess.run([hilsim, "run", ENGINE, "--mode", mode, "--duration", "0.1", "--out", out, "--set",
                           "logging.enabled=false", *args], capture_output=True, text=True, timeout=120)


def test_each_clock_is_named_in_the_summary_and_report_and_the_outputs_do_not_depend_on_it(hilsim: Path,
                                                                                          tmp_path: Path) -> None:
    auto = run(hilsim, tmp_path / "auto")
    mono = run(hilsim, tmp_path / "mono", "--set", "executive.clock=monotonic")
    assert auto.returncode == 0 and mono.returncode == 0, auto.stderr + mono.stderr
    clock = json.loads((tmp_path / "mono/report.json").read_text())["clock"]
    assert clock["source"] == "CLOCK_MONOTONIC" and clock["reason"] == "executive.clock: monotonic"
    assert "  clock: CLOCK_MONOTONIC (executive.clock: monotonic)\n" in mono.stdout
    clock = json.loads((tmp_path / "auto/report.json").read_text())["clock"]
    if tsc_usable():
        assert clock["source"] == "tsc" and clock["reason"] == "auto: the CPU reports constant_tsc and nonstop_tsc"
        assert clock["counter_hz"] > 1e8 and clock["calibration_s"] >= 0.020 - 1e-6  # at least its window
        assert clock["checked_after_s"] > 0 and abs(clock["drift_s"]) < 1e-3, clock
        assert "  clock: tsc at " in auto.stdout and " us from CLOCK_MONOTONIC after " in auto.stdout
    else:
        assert clock["source"] == "CLOCK_MONOTONIC" and clock["reason"].startswith("auto: the CPU does not report")
    assert (tmp_path / "auto/outputs.csv").read_bytes() == (tmp_path / "mono/outputs.csv").read_bytes()


@pytest.mark.skipif(not tsc_usable(), reason="the CPU does not keep a constant TSC")
def test_the_tsc_clock_paces_a_real_time_run(hilsim: Path, tmp_path: Path) -> None:
    r = run(hilsim, tmp_path / "rt", "--set", "executive.clock=tsc", "--set", "executive.priority=0", mode="realtime")
    assert r.returncode == 0, r.stdout + r.stderr
    report = json.loads((tmp_path / "rt/report.json").read_text())
    assert report["clock"]["source"] == "tsc" and report["clock"]["reason"] == "executive.clock: tsc"
    assert report["steps_done"] == report["steps_planned"] == 2000
    # A run lasts as long as it simulates (a wall-clock floor, not a judgement of speed: it is never shorter).
    assert report["wall_time_s"] >= 0.1 - 1e-3


def test_an_unknown_clock_is_refused_naming_the_choices(hilsim: Path, tmp_path: Path) -> None:
    r = run(hilsim, tmp_path / "bad", "--set", "executive.clock=rdtsc")
    assert r.returncode == 2
    assert "'executive.clock'" in r.stderr and "auto, tsc, monotonic" in r.stderr.replace("'", "").replace(" or", ","), r.stderr
