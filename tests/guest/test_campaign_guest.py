"""Campaigns in the guest, where a run can have a vcan of its own: a 4-run campaign on a
LocalCluster of 2 workers (one run made to fail) writes a row, a JUnit suite and a record per
run, and a rerun of the same folder skips all four; Ctrl-C of the same campaign's process group
keeps the finished runs and leaves no process; a campaign through a Dask scheduler and a
worker started as separate processes on localhost runs through `--scheduler`, every run's vcan
removed after it. One guest boot
runs them all; the tests read what they left. Wall times are printed, never judged."""

from __future__ import annotations

import csv
import json
import subprocess
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import pytest

from ecu_stub.campaign.run import FAIL, PASS, RunRecord

ROOT = Path(__file__).resolve().parents[2]
InGuest = Callable[..., subprocess.CompletedProcess[str]]  # the fixture in conftest.py
OUT = ROOT / "build/guest_campaign"
CAMPAIGNS = "tests/guest/campaign"

SCRIPT = f"""
set -u
out={OUT}
rm -rf $out && mkdir -p $out
step() {{  # NAME COMMAND...: its output, exit code and wall time
  name=$1; shift
  start=$(date +%s.%N)
  "$@" > $out/$name.txt 2>&1
  echo $? > $out/$name.rc
  echo $start $(date +%s.%N) > $out/$name.wall
}}
step first .venv/bin/ecu-stub campaign {CAMPAIGNS}/four_runs.yaml --workers 2 --emulated --out $out/four
cp $out/four/campaign.csv $out/first.csv
step rerun .venv/bin/ecu-stub campaign {CAMPAIGNS}/four_runs.yaml --workers 2 --emulated --out $out/four
# Ctrl-C of the whole campaign once a run has its record: with job control (set -m) the background
# job is a process group of its own that does not ignore SIGINT, as a terminal's foreground job.
set -m
.venv/bin/ecu-stub campaign {CAMPAIGNS}/four_runs.yaml --workers 2 --emulated --out $out/ctrlc > $out/ctrlc.txt 2>&1 &
group=$!
set +m
until compgen -G "$out/ctrlc/*/campaign_run.json" > /dev/null || ! kill -0 $group 2>/dev/null; do sleep 0.2; done
kill -INT -- -$group
wait $group; echo $? > $out/ctrlc.rc
pgrep -a -g $group > $out/ctrlc_left
ip -o link show | grep -c hcamp > $out/ctrlc_vcans
step ctrlc_list .venv/bin/ecu-stub campaign {CAMPAIGNS}/four_runs.yaml --emulated --out $out/ctrlc --list
.venv/bin/dask scheduler --host 127.0.0.1 --port 8786 --no-dashboard > $out/scheduler.txt 2>&1 & scheduler=$!
DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False .venv/bin/dask worker tcp://127.0.0.1:8786 --nworkers 2 --nthreads 1 --resources hilsim_run=1 --memory-limit 0 \\
  --no-dashboard \\
  > $out/worker.txt 2>&1 & worker=$!
step cluster .venv/bin/ecu-stub campaign {CAMPAIGNS}/two_runs.yaml --scheduler tcp://127.0.0.1:8786 --emulated \\
  --out $out/two
kill $worker $scheduler; wait
ip -o link show | grep -c hcamp > $out/leftover_vcans
true
"""


@pytest.fixture(scope="module")
def runs(in_guest: InGuest) -> Path:
    r = in_guest("bash", "-c", SCRIPT, timeout_s=2400, suite="campaigns")
    assert r.returncode == 0, r.stdout + r.stderr
    for name in ("first", "rerun", "cluster"):
        start, end = (float(t) for t in (OUT / f"{name}.wall").read_text().split())
        print(f"campaign step '{name}': {end - start:.1f} s guest wall")
    return OUT


def table(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


def test_a_campaign_on_two_workers_records_each_run_and_the_one_made_to_fail(runs: Path) -> None:
    text = (runs / "first.txt").read_text()
    assert (runs / "first.rc").read_text().strip() == "1", text  # one run failed
    assert "4 runs, 0 already done with the same inputs, 4 to run on 2 local Dask workers" in text, text
    rows = table(runs / "four/campaign.csv")
    assert len(rows) == 4 and all(r["run"].startswith("part_load_short-") for r in rows)  # named by inputs hash
    assert [r["verdict"] for r in rows] == ["PASS", "PASS", "PASS", "FAIL"], text
    assert [r["ecu.lambda.target"] for r in rows] == ["", "", "", "1.15"]
    assert float(rows[3]["lambda in band"]) > 1.03 and rows[3]["detail"].startswith("lambda in band: Lambda left")
    assert all(0.97 <= float(r["lambda in band"]) <= 1.03 for r in rows[:3])
    assert all(float(r["simulator run"]) == 20000 for r in rows)  # 1 s at 50 us, every run completed
    records = [json.loads((runs / "four" / r["run"] / "campaign_run.json").read_text()) for r in rows]
    assert all(len(r["cpus"]) == 1 and r["cpus"][0] in (0, 1) for r in records)  # a slot of the guest's two CPUs
    assert all(r["channel"] == f"hcamp{r['cpus'][0]}" for r in records)
    for r, record in zip(rows, records):  # each run a scenario folder of its own, on a bus of its own
        folder = runs / "four" / r["run"]
        report = json.loads((folder / "sim/report.json").read_text())
        assert report["mode"] == "lockstep" and report["end"] == "completed"
        # The simulator started under the slot's mask took its worker there.
        assert len(report["workers"]) == 1 and report["workers"][0]["core"] == record["cpus"][0]
        assert "hcamp" in (folder / "run.log").read_text().splitlines()[0]
        for name in ("scenario.csv", "run.mf4", "bus.blf", "bus.asc", "report.html"):
            assert (folder / name).is_file(), (folder, name)
    assert "offset_deg: 3.0" in (runs / "four" / rows[1]["run"] / "calibration.yaml").read_text()
    # run_plots: failed (the default): only the failed run has its scenario plot.
    assert [(runs / "four" / r["run"] / "scenario.png").exists() for r in rows] == [False, False, False, True]


def test_the_merged_junit_has_a_suite_per_run_and_a_case_per_assertion(runs: Path) -> None:
    suites = ET.parse(runs / "four/junit.xml").getroot().findall("testsuite")
    assert len(suites) == 4
    assert [s.get("failures") for s in suites] == ["0", "0", "0", "1"]
    cases = [c.get("name") for c in suites[3].findall("testcase")]
    assert cases == ["simulator run", "ECU watchdog", "lambda in band", "no lambda code"]
    failed = [c for c in suites[3].findall("testcase") if c.find("failure") is not None]
    assert [c.get("name") for c in failed] == ["lambda in band"]
    assert (runs / "four/campaign.png").read_bytes()[:4] == b"\x89PNG"


def test_a_rerun_skips_the_runs_whose_inputs_have_a_result(runs: Path) -> None:
    text = (runs / "rerun.txt").read_text()
    assert "4 runs, 4 already done with the same inputs, 0 to run" in text, text
    assert (runs / "rerun.rc").read_text().strip() == "1", text
    assert (runs / "four/campaign.csv").read_bytes() == (runs / "first.csv").read_bytes()


def test_ctrl_c_of_the_process_group_keeps_the_finished_runs_and_leaves_no_process(runs: Path) -> None:
    """Ctrl-C once the first run has its record, sent to the campaign's whole process group as a
    terminal sends it: the client, its Dask workers, their simulators."""
    text = (runs / "ctrlc.txt").read_text()
    assert (runs / "ctrlc.rc").read_text().strip() == "130", text
    rows = table(runs / "ctrlc/campaign.csv")  # whole: every run has its row
    assert len(rows) == 4, rows
    done = [r for r in rows if r["verdict"] != "NOT RUN"]
    assert 1 <= len(done) < 4, text
    assert f"ecu-stub: interrupted: {len(done)} of 4 runs have results (kept); the same command again runs the rest" \
        in text, text
    # The finished runs' records, and only theirs: whole, and what the rerun goes on from.
    recorded = {p.parent.name: RunRecord.from_json(p.read_text()) for p in (runs / "ctrlc").glob("*/campaign_run.json")}
    assert {r["run"]: r["verdict"] for r in done} == {k: r.status for k, r in recorded.items()}
    assert all(r.status in (PASS, FAIL) for r in recorded.values()), recorded
    listed = (runs / "ctrlc_list.txt").read_text()
    assert f"4 runs, {len(done)} already done with the same inputs, {4 - len(done)} to run" in listed, listed
    suites = ET.parse(runs / "ctrlc/junit.xml").getroot().findall("testsuite")
    assert [s.get("skipped") for s in suites] == ["0" if r["verdict"] != "NOT RUN" else "1" for r in rows]
    # Nothing of the group outlived the campaign (no simulator, ECU, Dask worker), no run's vcan left.
    assert (runs / "ctrlc_left").read_text() == "", (runs / "ctrlc_left").read_text()
    assert (runs / "ctrlc_vcans").read_text().strip() == "0"


def test_a_campaign_runs_through_a_separately_started_dask_scheduler(runs: Path) -> None:
    text = (runs / "cluster.txt").read_text()
    assert (runs / "cluster.rc").read_text().strip() == "0", text + (runs / "worker.txt").read_text()
    assert "2 to run on the scheduler at tcp://127.0.0.1:8786" in text, text
    rows = table(runs / "two/campaign.csv")
    assert [(r["ecu.spark.offset_deg"], r["verdict"]) for r in rows] == [("0.0", "PASS"), ("2.0", "PASS")]
    assert "Starting established connection" in (runs / "worker.txt").read_text()  # the worker process ran them
    assert (runs / "leftover_vcans").read_text().strip() == "0"  # every run's vcan removed after it

