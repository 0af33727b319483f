"""`hilsim check-host`, and the real-time conditions every real-time report states."""

from __future__ import annotations

import json
import os
import re
import struct
import subprocess
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ITEMS = ("worker CPUs", "virtual machine", "kernel preemption", "isolated CPUs", "tickless CPUs", "RCU callbacks",
         "real-time throttling", "idle states", "PM QoS CPU latency", "frequency governor", "SMT siblings",
         "IRQ affinity", "timer slack", "RLIMIT_MEMLOCK", "RLIMIT_RTPRIO", "SCHED_FIFO permission")


def run(hilsim: Path, *args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([hilsim, *map(str, args)], capture_output=True, text=True, timeout=120)


def test_check_host_reports_every_item_and_what_the_kernel_says(hilsim: Path) -> None:
    r = run(hilsim, "check-host", "--cpus", "0")
    lines = r.stdout.splitlines()
    found = {m.group(2).strip(): m.group(1) for line in lines
             if (m := re.match(r"^  (OK|WARN|FAIL) +(.+?)  ", line + "  ")) and not line.strip().startswith("fix:")}
    for item in ITEMS:
        assert any(k.startswith(item) for k in found), (item, r.stdout)
    counts = re.search(r"^(\d+) OK, (\d+) WARN, (\d+) FAIL$", lines[-1])
    assert counts, r.stdout
    assert r.returncode == (1 if int(counts.group(3)) else 0)
    runtime = Path("/proc/sys/kernel/sched_rt_runtime_us").read_text().strip()
    if runtime != "-1":
        assert f"kernel.sched_rt_runtime_us = {runtime} of" in r.stdout
    # Every WARN and FAIL says what fixes it.
    for i, line in enumerate(lines):
        if re.match(r"^  (WARN|FAIL) ", line):
            assert lines[i + 1].strip().startswith("fix: "), line


def test_check_host_rejects_a_bad_cpu_list(hilsim: Path) -> None:
    r = run(hilsim, "check-host", "--cpus", "1-x")
    assert r.returncode == 2
    assert "--cpus '1-x': expected a CPU list" in r.stderr
    r = run(hilsim, "check-host", "--cpus", "4095")
    assert r.returncode == 1
    assert "CPU 4095 is not online" in r.stdout


def test_a_real_time_report_states_pacing_latency_request_and_host(hilsim: Path, tmp_path: Path) -> None:
    r = run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--duration", "0.05", "--out", tmp_path,
            "--set", "logging.enabled=false", "--set", "executive.pacing=hybrid", "--set",
            "executive.spin_margin_us=200")
    assert r.returncode == 0, r.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["pacing"] == {"mode": "hybrid", "spin_margin_us": 200.0}
    lat = report["cpu_latency"]
    assert lat["requested_us"] == 0
    # Held where the device is writable (root here), refused with a reason otherwise.
    assert lat["held"] or "cpu_dma_latency" in lat["warning"]
    assert ("CPU latency request: 0 us, held for the run" in r.stdout) == lat["held"]
    items = [f["item"] for f in report["machine"]["host_check"]]
    assert items[:3] == ["worker CPUs", "virtual machine", "kernel preemption"]
    assert "worker CPUs 0-1" in r.stdout or "0-1 of online" in json.dumps(report["machine"]["host_check"][0])
    assert "Host (as found before the run, without its CPU latency request):" in r.stdout
    # As fast as possible: no request, no host check.
    r = run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--duration", "0.05", "--mode", "afap", "--out",
            tmp_path / "afap", "--set", "logging.enabled=false")
    report = json.loads((tmp_path / "afap/report.json").read_text())
    assert report["cpu_latency"]["requested_us"] == -1
    assert report["machine"]["host_check"] == []


def read_request(device: Path) -> int:
    return struct.unpack("i", device.read_bytes()[:4])[0]


def test_the_run_holds_the_latency_request_only_while_it_runs(hilsim: Path, tmp_path: Path) -> None:
    device = Path("/dev/cpu_dma_latency")
    if not (device.exists() and os.access(device, os.R_OK | os.W_OK)):
        pytest.skip("no writable /dev/cpu_dma_latency here: the refusal is reported (test above)")
    before = read_request(device)  # the smallest request other processes hold
    proc = subprocess.Popen([hilsim, "run", ROOT / "configs/two_lags.yaml", "--duration", "3", "--out", tmp_path,
                             "--set", "logging.enabled=false", "--set", "executive.cpu_latency_us=7"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = []
    try:
        deadline = time.monotonic() + 2.5
        while time.monotonic() < deadline and proc.poll() is None:
            seen.append(read_request(device))
            time.sleep(0.05)
    finally:
        out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert json.loads((tmp_path / "report.json").read_text())["cpu_latency"]["held"]
    assert min(seen) == min(7, before), seen
    assert read_request(device) == before  # released with the run
