"""Campaigns on the host: reading and checking a campaign file, its runs and
their input hashes, the Dask fan-out on a real LocalCluster (with stand-in
runs: the real runs need a vcan, tests/guest/test_campaign_guest.py runs
them), the skip of finished runs, Ctrl-C, a dead worker, and the results
(campaign.csv, junit.xml, campaign.png). The runs themselves, a CPU slot and
pinning, without a bus."""

from __future__ import annotations

import csv
import io
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import xml.etree.ElementTree as ET
from dataclasses import asdict, replace
from pathlib import Path

import pytest

from ecu_stub.campaign.spec import Campaign, RunSpec, load_campaign
from ecu_stub.campaign.fan_out import RECORD, Progress, fan_out, finished
from ecu_stub.campaign.results import plot, write_csv, write_junit
from ecu_stub.campaign.run import (ERROR, FAIL, PASS, RunRecord, cpu_slot, judged, pinned, pinned_workers,
                                   simulator_settings)
from ecu_stub.cli import main
from ecu_stub.bus.frames import FrameCodec
from ecu_stub.common.errors import ConfigError
from ecu_stub.scenario.outcome import Outcome
from ecu_stub.scenario.result import RunResult
from ecu_stub.scenario.runner import Deadline

ROOT = Path(__file__).resolve().parents[2]
CODEC = FrameCodec(ROOT / "configs/engine.dbc")
EXAMPLE = ROOT / "configs/campaigns/tip_in_spark_injector.yaml"
FOUR = ROOT / "tests/guest/campaign/four_runs.yaml"

# The stand-in runs, importable by name here and in the LocalCluster's worker processes.
sys.path.insert(0, str(Path(__file__).parent))
from campaign_stand_ins import stand_in  # noqa: E402


@pytest.fixture(autouse=True)
def workers_import_the_stand_ins(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PYTHONPATH", str(Path(__file__).parent))


def load(path: Path, hilsim: Path, out: Path, emulated: bool = False) -> Campaign:
    return load_campaign(path, CODEC, out=out, hilsim=hilsim, dbc=ROOT / "configs/engine.dbc", emulated=emulated)


def write_campaign(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "c.yaml"
    path.write_text(f"name: c\nscenarios: [{ROOT}/tests/guest/campaign/part_load_short.yaml]\n" + body)
    return path


def test_the_example_campaign_is_every_combination_of_its_grid(hilsim: Path, tmp_path: Path) -> None:
    c = load(EXAMPLE, hilsim, tmp_path)
    assert len(c.runs) == 6 and c.keys == ["ecu.spark.offset_deg", "sim.inputs.cyl1.injector_flow_fraction"]
    assert [tuple(r.variation.values()) for r in c.runs] == [(-4.0, 0.95), (-4.0, 1.05), (0.0, 0.95), (0.0, 1.05),
                                                             (4.0, 0.95), (4.0, 1.05)]
    r = c.runs[5]
    assert r.run_id == f"tip_in_2500rpm-{r.inputs_hash[:10]}" and r.folder == str((tmp_path / r.run_id).resolve())
    assert r.sim_settings == ("inputs.cyl1.injector_flow_fraction=1.05",)
    assert "offset_deg: 4.0" in r.calibration_yaml and c.figure == "full-load torque"
    assert r.partitions == (("airpath", "cyl1"), ("cyl2", "cyl3", "cyl4"))
    assert len({x.inputs_hash for x in c.runs}) == 6


def test_runs_lists_variations_and_faults_go_to_the_simulator(hilsim: Path, tmp_path: Path) -> None:
    path = write_campaign(tmp_path, "runs:\n  - {}\n  - faults: [{at_s: 0.5, input: cyl2.misfire, kind: stuck, value: 1}]\n")
    c = load(path, hilsim, tmp_path)
    assert [r.sim_settings for r in c.runs] == [
        (), ('can.faults=[{"at_s": 0.5, "input": "cyl2.misfire", "kind": "stuck", "value": 1}]',)]
    assert c.runs[0].calibration_yaml == "" and c.keys == ["faults"]


@pytest.mark.parametrize("body, message", [
    ("gird:\n  ecu.spark.offset_deg: [1]\n", r"c\.yaml:3: 'gird': unknown key.*did you mean 'grid'\?"),
    ("figure: lambda in band\n", r"c\.yaml:1: expected 'grid:'"),
    ("grid:\n  spark.offset_deg: [1]\n", r"c\.yaml:4: 'grid\.spark\.offset_deg': expected sim\.<simulator key>"),
    ("grid:\n  ecu.spark.offset_deg: []\n", r"c\.yaml:4: 'grid\.ecu\.spark\.offset_deg': expected a non-empty list"),
    ("grid:\n  ecu.spark.ofset_deg: [1]\n",
     r"c\.yaml:4: 'grid\.ecu\.spark\.ofset_deg': no key 'spark\.ofset_deg' in the ECU calibration .*ecu_stub\.yaml; "
     r"did you mean 'spark\.offset_deg'\?"),
    ("grid:\n  ecu.spark.offset_deg: [0]\n  ecu.lambda.target: [1.0, 3.0]\n",
     r"c\.yaml:5: 'grid\.ecu\.lambda\.target': the ECU calibration refuses ecu\.lambda\.target=3\.0: .*\[0\.7, 1\.5\]"),
    ("runs:\n  - {ecu.lambda.target: 1.0}\n  - {ecu.lambda.target: 3.0}\n",
     r"c\.yaml:5: 'runs\[1\]\.ecu\.lambda\.target': the ECU calibration refuses"),
    ("runs:\n  - {}\n  - {}\n", r"c\.yaml: two runs of part_load_short\.yaml have the same inputs \(as written\)"),
    ("grid:\n  ecu.spark.offset_deg: [1]\ncpus_per_run: 1.5\n",
     r"c\.yaml:5: 'cpus_per_run': expected a whole number of CPUs in \[1, 1024\], got 1\.5"),
    ("runs:\n  - {sim.inputs.cyl1.injector_flow_fractio: 1.05}\n",
     r"c\.yaml:4: 'runs\[0\]\.sim\.inputs\.cyl1\.injector_flow_fractio': the simulator refuses this variation of "
     r"part_load_short\.yaml: .*did you mean 'cyl1\.injector_flow_fraction'"),
    ("runs:\n  - {faults: [{at_s: 0.5, input: cyl9.misfire, kind: stuck, value: 1}]}\n",
     r"c\.yaml:4: 'runs\[0\]\.faults': the simulator refuses .*cyl9\.misfire"),
    ("grid:\n  ecu.spark.offset_deg: [1]\nrun_plots: failing\n",
     r"c\.yaml:5: 'run_plots': expected one of failed, all, none, got 'failing'; did you mean 'failed'\?"),
    ("grid:\n  ecu.spark.offset_deg: [1]\nfigure: lambda in bnd\n",
     r"c\.yaml:5: 'figure': no assertion 'lambda in bnd'.*did you mean 'lambda in band'\?"),
])
def test_a_bad_campaign_names_the_file_line_and_key(hilsim: Path, tmp_path: Path, body: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        load(write_campaign(tmp_path, body), hilsim, tmp_path)


def test_the_inputs_hash_follows_the_inputs_and_the_build_not_the_output_folder(hilsim: Path, tmp_path: Path) -> None:
    shutil.copytree(ROOT / "tests/guest/campaign", tmp_path / "c")
    shutil.copytree(ROOT / "configs", tmp_path / "configs")
    for f in (tmp_path / "c").glob("*.yaml"):
        f.write_text(f.read_text().replace("../../../configs/", "../configs/"))
    four = tmp_path / "c/four_runs.yaml"
    first = [r.inputs_hash for r in load(four, hilsim, tmp_path / "a").runs]
    assert first == [r.inputs_hash for r in load(four, hilsim, tmp_path / "b").runs]
    assert first != [r.inputs_hash for r in load(four, hilsim, tmp_path / "a", emulated=True).runs]
    params = tmp_path / "configs/params/engine.yaml"  # named by the simulator config, not by the campaign
    params.write_text(params.read_text() + "\n# changed\n")
    assert all(a != b for a, b in zip(first, (r.inputs_hash for r in load(four, hilsim, tmp_path / "a").runs)))
    params.write_text(params.read_text().removesuffix("\n# changed\n"))
    assert first == [r.inputs_hash for r in load(four, hilsim, tmp_path / "a").runs]
    # The ECU calibration: as a file where the run takes it as it is, as resolved where it varies a key
    # (a comment there changes nothing; a value does).
    calibration = tmp_path / "configs/ecu/ecu_stub.yaml"
    text = calibration.read_text()
    calibration.write_text(text + "\n# changed\n")
    assert [a != b for a, b in zip(first, (r.inputs_hash for r in load(four, hilsim, tmp_path / "a").runs))] == [
        True, False, True, False]
    assert "ki_per_s: 4.0" in text
    calibration.write_text(text.replace("ki_per_s: 4.0", "ki_per_s: 4.5"))
    assert all(a != b for a, b in zip(first, (r.inputs_hash for r in load(four, hilsim, tmp_path / "a").runs)))
    calibration.write_text(text)
    state = tmp_path / "configs/states/engine_2500rpm_part_load.json"
    state.write_text(state.read_text() + " ")
    assert all(a != b for a, b in zip(first, (r.inputs_hash for r in load(four, hilsim, tmp_path / "a").runs)))
    state.write_text(state.read_text()[:-1])
    assert first == [r.inputs_hash for r in load(four, hilsim, tmp_path / "a").runs]
    rebuilt = tmp_path / "hilsim"
    rebuilt.write_bytes(hilsim.read_bytes() + b"\0")
    rebuilt.chmod(0o755)
    assert all(a != b for a, b in zip(first, (r.inputs_hash for r in load(four, rebuilt, tmp_path / "a").runs)))


def test_a_run_is_pinned_to_its_slot(hilsim: Path, tmp_path: Path) -> None:
    assert pinned_workers((("airpath", "cyl1"), ("cyl2", "cyl3", "cyl4")), [3]) == \
        "executive.workers=[{cpu: 3, partitions: [airpath, cyl1, cyl2, cyl3, cyl4]}]"
    assert pinned_workers((("a",), ("b",), ("c",)), [4, 5]) == \
        "executive.workers=[{cpu: 4, partitions: [a, c]}, {cpu: 5, partitions: [b]}]"
    spec = load(FOUR, hilsim, tmp_path).runs[2]
    assert simulator_settings(spec, [1]) == ("inputs.cyl1.injector_flow_fraction=1.05",
                                             pinned_workers(spec.partitions, [1]), "can.cpu=1",
                                             "can.lockstep_timeout_s=30")


def test_the_check_holds_not_the_configs_cpus_but_its_workers_against_this_host(hilsim: Path, tmp_path: Path) -> None:
    """A run pins its workers to its slot, so the campaign's check of the simulator does not refuse
    CPUs in the config that this host lacks (the one-CPU guest has no CPU 1); the workers' partitions
    it still checks."""
    far = "[{cpu: 4000, partitions: [airpath, cyl1]}, {cpu: 4001, partitions: [cyl2, cyl3, cyl4]}]"
    spec = load(write_campaign(tmp_path, f"runs:\n  - {{sim.executive.workers: '{far}'}}\n"), hilsim, tmp_path).runs[0]
    assert spec.partitions == (("airpath", "cyl1"), ("cyl2", "cyl3", "cyl4"))
    missing = "[{cpu: 4000, partitions: [airpath, cyl1]}, {cpu: 4001, partitions: [cyl2, cyl3]}]"
    with pytest.raises(ConfigError, match=r"c\.yaml:4: 'runs\[0\]\.sim\.executive\.workers': the simulator "
                       r"refuses .*partition 'cyl4' is mapped to no worker"):
        load(write_campaign(tmp_path, f"runs:\n  - {{sim.executive.workers: '{missing}'}}\n"), hilsim, tmp_path)


def test_a_runs_thread_and_the_simulator_it_starts_stay_on_its_slot(hilsim: Path, tmp_path: Path) -> None:
    """The bench and ECU's thread takes the slot's CPUs, the simulator inherits them, and hilsim
    takes a worker on the slot's CPU (not CPU 0) under that mask."""
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) < 2:
        pytest.skip("needs two CPUs: a slot that is not all of them")
    before, slot, outside = os.sched_getaffinity(0), cpus[-1], cpus[0]

    def sim(cpu: int) -> subprocess.CompletedProcess[str]:
        return subprocess.run([hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--duration", "0.01",
                               "--set", f"executive.workers=[{{cpu: {cpu}, partitions: [lag1, lag2]}}]",
                               "--out", tmp_path / f"cpu{cpu}"], capture_output=True, text=True)

    with pinned([slot]):
        assert os.sched_getaffinity(0) == {slot}
        inside, other = sim(slot), sim(outside)
    assert os.sched_getaffinity(0) == before
    assert inside.returncode == 0, inside.stderr
    assert other.returncode == 2 and f"CPU {outside} does not exist here or is outside this process's affinity " \
        f"(it may use CPUs {slot};" in other.stderr, other.stderr


def test_runs_on_one_host_never_share_a_cpu_whatever_their_cpus_per_run() -> None:
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) != 2:
        pytest.skip("written for a machine of two CPUs, like this VM")
    with cpu_slot(1, 1.0) as a, cpu_slot(1, 1.0) as b:
        assert (a, b) == ([cpus[0]], [cpus[1]])
        with pytest.raises(Exception, match="no 1 free CPUs"):  # a third run waits (here 0.3 s)
            with cpu_slot(1, 0.3):
                pass
    with cpu_slot(1, 1.0):  # one CPU held: a run of two waits for it
        with pytest.raises(Exception, match="no 2 free CPUs"):
            with cpu_slot(2, 0.3):
                pass
    with cpu_slot(2, 1.0) as both:
        assert both == cpus


def grid(tmp_path: Path, hilsim: Path, values: str) -> Campaign:
    return load(write_campaign(tmp_path, f"grid:\n  ecu.spark.offset_deg: [{values}]\n"), hilsim, tmp_path / "out")


def test_the_fan_out_records_passes_failures_and_a_dead_worker_and_reruns_only_the_error(hilsim: Path,
                                                                                        tmp_path: Path) -> None:
    c = grid(tmp_path, hilsim, "0.0, 1.0, 2.0, 0.5")
    log = io.StringIO()
    records, interrupted = fan_out(c.runs, scheduler=None, workers=2, run=stand_in, stream=log)
    by_id = {r.run_id: r for r in records}
    assert not interrupted and len(records) == 4
    assert [by_id[s.run_id].status for s in c.runs] == [PASS, FAIL, ERROR, PASS]
    assert "worker died" in by_id[c.runs[2].run_id].detail
    attempts = Path(c.runs[2].folder).with_suffix(".attempts")
    assert attempts.read_text() == "x"  # recorded at its worker's first death, not retried
    # No profiler sampling the run's thread in the workers.
    assert {Path(s.folder).with_suffix(".profiler").read_text() for s in c.runs} == {"False"}
    assert log.getvalue().count("\n") >= 4 and "4/4 done, 2 failed" in log.getvalue()
    for s in c.runs:  # each record in its run's folder, as it arrived
        assert RunRecord.from_json((Path(s.folder) / RECORD).read_text()) == by_id[s.run_id]
    assert [finished(s) is not None for s in c.runs] == [True, True, False, True]  # the error runs again
    assert finished(replace(c.runs[0], inputs_hash="other")) is None


def test_ctrl_c_keeps_the_finished_runs_and_cancels_the_rest(hilsim: Path, tmp_path: Path) -> None:
    c = grid(tmp_path, hilsim, "0.0, 25.0, 26.0")  # the two last take 10 s

    class Interrupting(io.StringIO):
        def write(self, s: str) -> int:  # Ctrl-C once the first run has finished
            if "PASS " in s:
                threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGINT)).start()
            return super().write(s)

    records, interrupted = fan_out(c.runs, scheduler=None, workers=2, run=stand_in, stream=Interrupting())
    assert interrupted and [r.run_id for r in records] == [c.runs[0].run_id]
    assert finished(c.runs[0]) is not None and finished(c.runs[1]) is None


def records_of(c: Campaign) -> dict[str, RunRecord]:
    out = {}
    for s, status in zip(c.runs, (PASS, FAIL, ERROR)):
        outcomes = [] if status == ERROR else [
            {"name": "simulator run", "passed": True, "detail": "completed", "judged": True, "value": 20000.0},
            {"name": "lambda in band", "passed": status == PASS, "detail": "x", "judged": True, "value": 1.01 + s.index}]
        out[s.run_id] = RunRecord(s.run_id, s.inputs_hash, status, 12.5, "" if status == PASS else "broke",
                                  outcomes, log_tail="the log")
    return out


def test_the_table_the_junit_and_the_plot_have_a_row_a_suite_and_a_point_per_run(hilsim: Path, tmp_path: Path) -> None:
    c = grid(tmp_path, hilsim, "0.0, 1.0, 2.0, 3.0")
    records = records_of(c)  # the fourth run not run (a Ctrl-C)
    write_csv(c, records, tmp_path / "campaign.csv")
    with (tmp_path / "campaign.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["verdict"] for r in rows] == ["PASS", "FAIL", "ERROR", "NOT RUN"]
    assert [r["ecu.spark.offset_deg"] for r in rows] == ["0.0", "1.0", "2.0", "3.0"]
    assert rows[1]["lambda in band"] == "2.01" and rows[0]["simulator run"] == "20000"
    assert rows[2]["lambda in band"] == "nan" and rows[1]["detail"] == "broke" and rows[0]["wall_s"] == "12.5"
    write_junit(c, records, tmp_path / "junit.xml")
    suites = ET.parse(tmp_path / "junit.xml").getroot().findall("testsuite")
    assert [s.get("name") for s in suites] == [f"{r.run_id} ecu.spark.offset_deg={v}" for r, v in
                                               zip(c.runs, ("0.0", "1.0", "2.0", "3.0"))]
    assert [(s.get("tests"), s.get("failures"), s.get("errors"), s.get("skipped")) for s in suites] == [
        ("2", "0", "0", "0"), ("2", "1", "0", "0"), ("1", "0", "1", "0"), ("1", "0", "0", "1")]
    assert "the log" in suites[2].find("testcase/error").text
    png = plot(c, records, tmp_path / "campaign.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_progress_tells_done_failed_running_and_the_time_left() -> None:
    p = Progress(4, io.StringIO())
    assert "0/4 done, 0 failed, 2 running" in p.line(2) and "time left after the first run" in p.line(2)
    p.start -= 10.0
    p.finished_one(RunRecord("000-x", "h", FAIL, 10.0, "why"), 1)
    text = p.stream.getvalue()
    assert "FAIL  000-x (10.0 s): why" in text and "1/4 done, 1 failed, 1 running" in text and "~30 s left" in text


def test_the_command_without_socketcan_says_to_use_the_guest(hilsim: Path, tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    if os.path.exists("/proc/net/can"):
        pytest.skip("this kernel has SocketCAN")
    assert main(["campaign", str(FOUR), "--out", str(tmp_path), "--hilsim", str(hilsim)]) == 3
    assert "tools/campaign.sh runs the campaign inside the guest harness" in capsys.readouterr().err
    assert main(["campaign", str(FOUR), "--out", str(tmp_path), "--hilsim", str(hilsim), "--list"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^  3  part_load_short-[0-9a-f]{10}  to do  ecu\.lambda\.target=1\.15$", out, re.M), out
    assert "4 runs, 0 already done" in out


def test_no_workers_is_refused_naming_the_option(hilsim: Path, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    for n in ("0", "-2", "two"):
        with pytest.raises(SystemExit) as e:
            main(["campaign", str(FOUR), "--out", str(tmp_path), "--hilsim", str(hilsim), "--workers", n, "--list"])
        assert e.value.code == 2
        assert ("ecu-stub campaign: error: argument --workers: expected a whole number of local Dask workers, "
                f"at least 1, got '{n}'") in capsys.readouterr().err


def test_one_run_on_one_worker_is_said_in_the_singular(hilsim: Path, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    path = write_campaign(tmp_path, "runs:\n  - {}\n")
    assert main(["campaign", str(path), "--out", str(tmp_path / "out"), "--hilsim", str(hilsim), "--workers", "1",
                 "--list"]) == 0
    assert "1 run, 0 already done with the same inputs, 1 to run on 1 local Dask worker;" in capsys.readouterr().out


def test_a_campaign_refused_for_want_of_socketcan_leaves_no_folder(hilsim: Path, tmp_path: Path) -> None:
    if os.path.exists("/proc/net/can"):
        pytest.skip("this kernel has SocketCAN")
    assert main(["campaign", str(FOUR), "--out", str(tmp_path / "new/out"), "--hilsim", str(hilsim)]) == 3
    assert not (tmp_path / "new").exists()


def test_a_process_past_its_deadline_is_killed_and_one_within_it_is_not() -> None:
    slow = subprocess.Popen(["sleep", "30"])
    watch = Deadline(slow, 0.2)
    while not watch.ended():
        pass
    assert watch.killed and slow.returncode == -signal.SIGKILL
    quick = subprocess.Popen(["true"])
    watch = Deadline(quick, 0.0)  # no limit
    while not watch.ended():
        pass
    assert not watch.killed and quick.returncode == 0


@pytest.mark.parametrize("timed_out, rc, report, passed, status, detail", [
    (False, 0, {"end": "completed"}, True, PASS, ""),
    (False, 1, {"end": "lockstep_failed"}, False, FAIL, "simulator run: ended early"),  # a verdict: it stands
    (True, -9, None, False, ERROR, "timed out after 5 s (the campaign's timeout_s)"),
    (False, -9, {"end": "stopped"}, False, ERROR, "the simulator ended with exit code -9 (killed by a signal)"),
    (False, 1, {"end": "stopped"}, False, ERROR, "the simulator was stopped by a signal before the run's end"),
    (False, 2, None, False, ERROR, "the simulator ended with exit code 2 and no report"),
])
def test_a_run_without_a_verdict_to_trust_is_an_error_and_runs_again(timed_out: bool, rc: int, report: dict | None,
                                                                     passed: bool, status: str, detail: str) -> None:
    outcomes = [Outcome("simulator run", passed, "ended early" if not passed else "completed")]
    result = RunResult(None, None, report, rc, [], [], outcomes, timed_out=timed_out)  # type: ignore[arg-type]
    record = RunRecord("r", "h", "", 0.0, "")
    judged(record, result, 5.0)
    assert (record.status, record.detail) == (status, detail)
    assert record.outcomes == [asdict(o) for o in outcomes]


def test_the_build_hash_covers_every_module_of_every_subpackage(tmp_path: Path) -> None:
    import shutil

    from ecu_stub.campaign.spec import PACKAGE, build_hash

    package = tmp_path / "ecu_stub"
    shutil.copytree(PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__"))
    hilsim = tmp_path / "hilsim"
    hilsim.write_bytes(b"the simulator")
    before = build_hash(hilsim, package)
    assert before == build_hash(hilsim, PACKAGE) and (package / "scenario/runner.py").is_file()
    nested = package / "scenario/runner.py"
    nested.write_text(nested.read_text() + "# a change\n")
    changed = build_hash(hilsim, package)
    assert changed != before
    nested.rename(package / "bus/runner.py")  # the same text in another subpackage is another build
    assert build_hash(hilsim, package) not in (before, changed)
