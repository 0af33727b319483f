"""A run owns its output folder: no second run at once, nothing left of an earlier run."""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run(hilsim: Path, *args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([hilsim, *map(str, args)], capture_output=True, text=True, timeout=120)


def test_a_second_run_into_a_folder_in_use_is_refused(hilsim: Path, tmp_path: Path) -> None:
    first = subprocess.Popen([hilsim, "run", ROOT / "configs/two_lags.yaml", "--duration", "2", "--out", tmp_path],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lock = tmp_path / ".hilsim.lock"
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not (lock.exists() and lock.read_text().strip() == str(first.pid)):
            time.sleep(0.02)
        second = run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--out", tmp_path)
        assert second.returncode == 3
        assert f"the output folder '{tmp_path}' is in use by another run (pid {first.pid})" in second.stderr
    finally:
        out, err = first.communicate(timeout=60)
    assert first.returncode == 0, err
    # The first run's files are all its own, and whole.
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["steps_done"] == 2000 and report["mode"] == "realtime"
    # Once it has ended the folder is free again (the lock went with the process).
    assert run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--out", tmp_path,
               "--duration", "0.1").returncode == 0


def test_an_earlier_runs_files_are_cleared_and_named(hilsim: Path, tmp_path: Path) -> None:
    assert run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--out", tmp_path).returncode == 0
    assert (tmp_path / "run.lcmlog").exists()
    (tmp_path / "notes.txt").write_text("mine")
    r = run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--out", tmp_path,
            "--duration", "0.5", "--set", "logging.enabled=false")
    assert r.returncode == 0, r.stderr
    assert ("cleared the earlier run's report.json, outputs.csv, step_timing.csv, run.lcmlog in "
            f"{tmp_path}") in r.stdout
    assert not (tmp_path / "run.lcmlog").exists()  # not this run's: gone
    assert json.loads((tmp_path / "report.json").read_text())["steps_done"] == 500
    assert (tmp_path / "notes.txt").read_text() == "mine"  # not a run's file: left alone


def test_what_a_run_killed_while_writing_left_is_cleared_too(hilsim: Path, tmp_path: Path) -> None:
    """A run writes each file as NAME.part and renames it when whole: a run killed in between
    leaves the part, which the next run into the folder clears with the rest."""
    (tmp_path / "report.json.part").write_text('{"half of a re')
    r = run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--out", tmp_path, "--duration", "0.1")
    assert r.returncode == 0, r.stderr
    assert f"cleared the earlier run's report.json.part in {tmp_path}" in r.stdout
    assert not (tmp_path / "report.json.part").exists() and not list(tmp_path.glob("*.part"))
    assert json.loads((tmp_path / "report.json").read_text())["steps_done"] == 100


def test_a_run_refused_at_set_up_keeps_the_earlier_runs_files(hilsim: Path, tmp_path: Path) -> None:
    assert run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--out", tmp_path).returncode == 0
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file() and p.name != ".hilsim.lock"}
    # A CAN-enabled run on a host without SocketCAN (or without that interface) is refused with exit 3.
    r = run(hilsim, "run", ROOT / "configs/engine_can.yaml", "--duration", "0.01", "--out", tmp_path,
            "--can-interface", "hilsimnone0")
    assert r.returncode == 3, r.stderr
    after = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file() and p.name != ".hilsim.lock"}
    assert after == before
