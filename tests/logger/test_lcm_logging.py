"""The LCM log end to end: hilsim writes it, LCM's own tools record and replay
it, ecu-stub's tools turn it into CSV and find its gaps."""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import lcm
import numpy as np
import pytest

from ecu_stub.cli import main
from ecu_stub.files.lcm_log import Gap, RunLog, find_gaps, gap_report, lcm_types, read_log, write_csvs
from ecu_stub.common.run_folder import load_trace

ROOT = Path(__file__).resolve().parents[2]
ENGINE = ROOT / "configs/engine_2500rpm.yaml"
# A private multicast group, only ever inside the test's own network namespace.
UDPM = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"


def report_channels(run: Path) -> dict[str, dict]:
    return {c["channel"]: c for c in json.loads((run / "report.json").read_text())["logging"]["channels"]}


def test_gaps_are_found_before_between_and_after_the_records() -> None:
    assert find_gaps([0, 1, 2], 3) == []
    assert find_gaps([2, 3, 7], 10) == [Gap(0, 2), Gap(4, 3), Gap(8, 2)]
    assert find_gaps([0, 1], None) == []  # without the summary the tail is unknown
    assert find_gaps([], 4) == [Gap(0, 4)]


def test_the_generated_types_are_importable_from_the_venv_without_pythonpath() -> None:
    """tools/setup.sh ships hilsim_lcm in the venv: a user's script needs no PYTHONPATH."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "HILSIM_LCM_TYPES")}
    r = subprocess.run([sys.executable, "-c", "import hilsim_lcm; print(hilsim_lcm.log_summary_t.__name__)"],
                       capture_output=True, text=True, env=env, cwd="/")
    assert r.returncode == 0 and r.stdout == "log_summary_t\n", r.stderr


def test_the_report_says_how_many_steps_were_done_of_those_planned(tmp_path: Path) -> None:
    """A run stopped early (a signal, a solver failure): the summary's count,
    not the planned one; without a summary, that the count is unknown."""
    t = lcm_types()
    meta = t.run_metadata_t()
    meta.config_file, meta.mode, meta.steps = "configs/two_lags.yaml", "realtime", 3000
    summary = t.log_summary_t()
    summary.steps_done = 1482
    log = RunLog(tmp_path / "run.lcmlog", meta, {}, {}, summary, {})
    assert gap_report(log).splitlines()[0] == (f"LCM log {tmp_path}/run.lcmlog: configs/two_lags.yaml, realtime, "
                                               "1482 of 3000 steps done")
    log.summary = None
    assert "3000 steps planned, how many were done is unknown" in gap_report(log).splitlines()[0]


def test_five_seconds_as_fast_as_possible_log_every_step_of_every_partition(hilsim: Path, tmp_path: Path) -> None:
    """The file provider, 100 000 steps of the five engine partitions, the
    logger draining beside the worker. Rings that hold the whole run (about
    140 MB): no record can be dropped however little CPU the logger thread
    gets, so every one must be in the log (drops under a starved logger: the
    next test)."""
    steps = 100_000
    run = tmp_path / "run"
    r = subprocess.run([hilsim, "run", ENGINE, "--duration", "5", "--out", run,
                        "--set", "executive.workers=[{cpu: 0, partitions: [airpath, cyl1, cyl2, cyl3, cyl4]}]",
                        "--set", "logging.cpu=1", "--set", f"logging.ring_capacity={steps}",
                        "--set", "trace.every_n_steps=1000"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr
    assert "LCM log on file://" in r.stdout
    log = read_log(run)
    assert log.metadata.steps == steps and log.summary.steps_done == steps
    signals = [f"HILSIM_SIGNALS_{p}" for p in ("airpath", "cyl1", "cyl2", "cyl3", "cyl4")]
    assert sorted(log.channels) == sorted(signals + ["HILSIM_TIMING_W0"])
    for name, ch in log.channels.items():
        assert len(ch.messages) == steps, name
        assert ch.gaps == [] and ch.offered == steps and ch.dropped == 0, name
        assert [m.step for m in ch.messages] == list(range(steps)), name
    assert all(c["dropped"] == 0 and c["published"] == steps for c in report_channels(run).values())

    # The logged values are the run's outputs (outputs.csv holds every 1000th step).
    trace = load_trace(run)
    airpath = log.channels["HILSIM_SIGNALS_airpath"].messages
    names = log.catalogs["HILSIM_SIGNALS_airpath"].names
    p_im = names.index("airpath.p_im")
    logged = np.array([airpath[k].values[p_im] for k in range(0, steps, 1000)])
    # (the trace also ends with the outputs at the end time, which no step logs)
    np.testing.assert_allclose(logged, trace.column("airpath/airpath.p_im")[:len(logged)], rtol=1e-12)

    written = write_csvs(log, tmp_path / "csv")
    assert len(written) == 7
    with (tmp_path / "csv/HILSIM_SIGNALS_cyl3.csv").open() as f:
        rows = list(csv.reader(f))
    assert len(rows) == steps + 1
    assert rows[0][:4] == ["seq", "step", "t_s", "cyl3/" + log.catalogs["HILSIM_SIGNALS_cyl3"].names[0] + " ["
                           + log.catalogs["HILSIM_SIGNALS_cyl3"].units[0] + "]"]
    with (tmp_path / "csv/channels.csv").open() as f:
        summary = {row["channel"]: row for row in csv.DictReader(f)}
    assert all(row["missing"] == "0" and row["records"] == str(steps) for row in summary.values())


def test_whatever_the_logger_thread_gets_every_record_is_in_the_log_or_counted_as_dropped(
        hilsim: Path, tmp_path: Path) -> None:
    """Small rings drained every millisecond while the workers run as fast as
    possible: how many records a full ring drops depends on the CPU the logger
    thread gets, the accounting must not. Every record offered is published or
    counted as dropped, the log lacks exactly the dropped ones, and what it
    holds is in order and is what ran."""
    steps = 10_000
    run = tmp_path / "run"
    r = subprocess.run([hilsim, "run", ENGINE, "--duration", "0.5", "--out", run,
                        "--set", "logging.ring_capacity=256", "--set", "logging.drain_period_s=0.001",
                        "--set", "trace.every_n_steps=100"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr
    reported = report_channels(run)
    log = read_log(run)
    assert log.summary.steps_done == steps
    assert sorted(log.channels) == sorted(reported)
    for name, ch in log.channels.items():
        assert ch.offered == reported[name]["offered"] == steps, name
        assert ch.published + ch.dropped == steps and ch.published == reported[name]["published"], name
        assert ch.dropped == reported[name]["dropped"], name
        seqs = [m.seq for m in ch.messages]
        assert seqs == sorted(set(seqs)) and [m.step for m in ch.messages] == seqs, name  # in order, once each
        assert len(ch.messages) == ch.published, name
        assert ch.missing == ch.dropped and ch.lost_in_transport == 0, name  # the only gaps: the counted drops
    trace = load_trace(run)
    airpath = {m.step: m for m in log.channels["HILSIM_SIGNALS_airpath"].messages}
    p_im = log.catalogs["HILSIM_SIGNALS_airpath"].names.index("airpath.p_im")
    pairs = [(airpath[k].values[p_im], y) for k, y in zip(range(0, steps, 100), trace.column("airpath/airpath.p_im"))
             if k in airpath]
    assert pairs  # step 0 at least: the first records go into empty rings
    np.testing.assert_allclose(*zip(*pairs), rtol=1e-12)


def test_a_tiny_ring_drops_are_counted_in_the_report_and_seen_as_gaps(hilsim: Path, tmp_path: Path) -> None:
    run = tmp_path / "run"
    r = subprocess.run([hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--out", run,
                        "--set", "logging.ring_capacity=3", "--set", "logging.drain_period_s=5"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr
    assert "records dropped by full rings: raise logging.ring_capacity" in r.stdout
    reported = report_channels(run)
    log = read_log(run)
    for name, ch in log.channels.items():
        assert reported[name]["offered"] == 3000
        assert reported[name]["dropped"] == 3000 - 3 == ch.dropped, name
        assert [m.seq for m in ch.messages] == [0, 1, 2]
        assert ch.gaps == [Gap(3, 2997)] and ch.lost_in_transport == 0, name
    assert main(["lcm-csv", str(run), "-o", str(tmp_path / "csv"), "--strict"]) == 1


def test_the_log_replays_with_lcm_logplayer(hilsim: Path, tmp_path: Path) -> None:
    run = tmp_path / "run"
    subprocess.run([hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--duration", "1", "--out", run],
                   check=True, capture_output=True)
    replay = tmp_path / "replay.lcmlog"
    subprocess.run(["lcm-logplayer", f"--lcm-url=file://{replay}?mode=w", run / "run.lcmlog"],
                   check=True, capture_output=True, timeout=60)
    original = [(e.channel, e.data) for e in lcm.EventLog(str(run / "run.lcmlog"), "r")]
    replayed = [(e.channel, e.data) for e in lcm.EventLog(str(replay), "r")]
    assert len(original) == 1 + 2 + 4 * 1000 + 1  # run, 2 catalogs, 2 signals + 2 timing channels, summary
    assert replayed == original


def test_errors_name_the_channel_or_the_log_url(hilsim: Path, tmp_path: Path) -> None:
    r = subprocess.run([hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--out", tmp_path / "a",
                        "--set", "logging.every.HILSIM_SIGNALS_lag=5"], capture_output=True, text=True)
    assert r.returncode == 2
    assert "'logging.every.HILSIM_SIGNALS_lag': no channel called 'HILSIM_SIGNALS_lag'" in r.stderr
    assert "did you mean 'HILSIM_SIGNALS_lag1'" in r.stderr
    r = subprocess.run([hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--out", tmp_path / "b",
                        "--set", "logging.url=file:///nonexistent/dir/x.lcmlog?mode=w"], capture_output=True, text=True)
    assert r.returncode == 3
    assert "LCM cannot open 'file:///nonexistent/dir/x.lcmlog?mode=w'" in r.stderr
    assert not (tmp_path / "b/report.json").exists()


def test_lcm_default_url_is_respected(hilsim: Path, tmp_path: Path) -> None:
    elsewhere = tmp_path / "elsewhere.lcmlog"
    r = subprocess.run([hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--duration", "0.1",
                        "--out", tmp_path / "run"], capture_output=True, text=True,
                       env={"LCM_DEFAULT_URL": f"file://{elsewhere}?mode=w", "PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stderr
    assert not (tmp_path / "run/run.lcmlog").exists()
    assert len(read_log(elsewhere).channels["HILSIM_SIGNALS_lag1"].messages) == 100


def netns_available() -> str:
    if shutil.which("unshare") is None or shutil.which("lcm-logger") is None:
        return "needs unshare (util-linux) and lcm-logger (liblcm-bin)"
    r = subprocess.run(["unshare", "-n", "true"], capture_output=True, text=True)
    return "" if r.returncode == 0 else f"cannot make a network namespace here: {r.stderr.strip()}"


def test_a_realtime_run_over_udpm_recorded_by_lcm_logger_accounts_for_every_record(
        hilsim: Path, tmp_path: Path) -> None:
    """udpm in a private network namespace (multicast never leaves it), the
    engine in real time at a 100 us step, Debian's lcm-logger recording.
    Signals every 10 steps: lcm-logger 1.3.1 keeps up with ~7 000 messages/s
    here and drops (in its own queue, not the kernel's) at 35 000/s. Every
    record the simulator offered is either in the recording or reported as a
    gap; the run's report says none were dropped before LCM."""
    why = netns_available()
    if why:
        pytest.fail(why)  # the CI machines have both: a missing one is a broken setup
    run, recording = tmp_path / "run", tmp_path / "recorded.lcmlog"
    script = tmp_path / "netns.sh"
    script.write_text(textwrap.dedent(f"""\
        set -eu
        ip link set lo up
        ip route add 239.0.0.0/8 dev lo
        lcm-logger --quiet --force --lcm-url='{UDPM}' {recording} & logger=$!
        sleep 1
        {hilsim} run {ENGINE} --mode realtime --duration 2 --out {run} \\
          --set executive.communication_step_s=1e-4 --set logging.url='{UDPM}' \\
          --set logging.every_n_steps=10 --set logging.drain_period_s=0.001 --set trace.every_n_steps=100
        sleep 1
        kill -INT $logger
        wait $logger || true
        """))
    r = subprocess.run(["unshare", "-n", "bash", script], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "LCM log on udpm://" in r.stdout
    reported = report_channels(run)
    log = read_log(recording)
    assert log.metadata is not None and log.metadata.mode == "realtime"
    assert log.summary is not None, "the summary is sent last, after a quiet second"
    assert sorted(log.channels) == sorted(reported)
    for name, ch in log.channels.items():
        offered = reported[name]["offered"]
        assert offered == 2000 and reported[name]["dropped"] == 0, name
        received = [m.seq for m in ch.messages]
        assert len(set(received)) == len(received) and max(received) < offered, name
        # What the tool reports missing is exactly what the simulator sent and this recording lacks.
        assert ch.offered == offered, name
        assert ch.missing == ch.lost_in_transport == offered - len(received), name
    # and what arrived is what ran: the recorded intake pressure against outputs.csv
    trace = load_trace(run)
    airpath = {m.step: m for m in log.channels["HILSIM_SIGNALS_airpath"].messages}
    p_im = log.catalogs["HILSIM_SIGNALS_airpath"].names.index("airpath.p_im")
    pairs = [(airpath[k].values[p_im], y) for k, y in
             zip(range(0, 20000, 100), trace.column("airpath/airpath.p_im")) if k in airpath]
    assert len(pairs) > 150
    np.testing.assert_allclose(*zip(*pairs), rtol=1e-12)


def test_lcm_plot_draws_chosen_signals_and_offers_the_nearest_names(two_lags_run: Path, tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "lags.png"
    assert main(["lcm-plot", str(two_lags_run), "-s", "lag1/lag1.y", "-s", "lag2/lag2.y", "-o", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["lcm-plot", str(two_lags_run), "-s", "lag3/lag3.y", "-o", str(png)]) == 2
    err = capsys.readouterr().err
    # The nearest first (difflib's order: the two are as near), no list of every signal.
    assert "no signal 'lag3/lag3.y' in " in err, err
    assert err.endswith("; did you mean 'lag2/lag2.y' or 'lag1/lag1.y'?\n"), err


def test_an_unknown_signal_of_a_large_log_offers_a_few_names_not_every_signal(engine_run: Path, tmp_path: Path,
                                                                             capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "x.png"
    assert main(["lcm-plot", str(engine_run), "-s", "airpath/sensors.lamda", "-o", str(png)]) == 2
    err = capsys.readouterr().err
    assert "no signal 'airpath/sensors.lamda'" in err and "did you mean 'airpath/sensors.lambda'" in err, err
    assert err.count("/") < 10, err  # the few nearest (and the log's path), not the engine's hundreds of signals
    assert main(["lcm-plot", str(engine_run), "-s", "boost", "-o", str(png)]) == 2  # nothing near: how they are named
    err = capsys.readouterr().err
    assert re.search(r"no signal 'boost' in .*run\.lcmlog \(its \d{3,} signals are named PARTITION/PORT, "
                     r"e\.g\. '\w+/[\w.]+'\)$", err.strip()), err


def test_a_file_that_is_not_a_log_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "x.lcmlog"
    bad.write_bytes(b"not an lcm log at all")
    assert main(["lcm-csv", str(bad)]) == 2
    assert f"{bad}: not an LCM log" in capsys.readouterr().err
