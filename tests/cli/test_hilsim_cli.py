"""The hilsim command line: exit codes and messages a user sees."""

from __future__ import annotations

import json
import math
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def run(hilsim: Path, *args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([hilsim, *map(str, args)], capture_output=True, text=True, timeout=120)


def test_version_and_help(hilsim: Path) -> None:
    assert run(hilsim, "--version").stdout.startswith("hilsim ")
    help_text = run(hilsim, "run", "--help").stdout
    for option in ("--duration", "--mode", "--out"):
        assert option in help_text


def test_run_writes_a_report_computed_by_the_run(two_lags_run: Path) -> None:
    report = json.loads((two_lags_run / "report.json").read_text())
    assert report["end"] == "completed"
    assert report["steps_done"] == 2000
    assert report["mode"] == "afap"
    # lag1 follows 1 - exp(-t/tau), tau = 0.5 s, at the end time of the run
    t = report["final_outputs_t_s"]
    assert t == pytest.approx(2.0)
    lag1 = next(p for p in report["partitions"] if p["name"] == "lag1")
    assert math.isclose(lag1["final_outputs"]["lag1.y"]["value"], 1 - math.exp(-t / 0.5), rel_tol=1e-6)
    assert lag1["solver_stats"]["steps"] == 4000  # rk4 at 0.5 ms, 2000 steps of 1 ms
    lines = (two_lags_run / "outputs.csv").read_text().splitlines()
    assert lines[0] == "t [s],lag1/lag1.y [1],lag2/lag2.y [1]"
    # t = 0, 1 ms, ... and the outputs at the end time, 2 s
    assert len(lines) == 2002
    assert float(lines[-1].split(",")[0]) == pytest.approx(2.0)
    assert math.isclose(float(lines[-1].split(",")[1]), 1 - math.exp(-2.0 / 0.5), rel_tol=1e-6)


def test_misspelt_key_exits_2_naming_file_line_and_key(hilsim: Path, tmp_path: Path) -> None:
    text = (ROOT / "configs/two_lags.yaml").read_text().replace("coupling:", "couplnig:")
    (tmp_path / "params").mkdir()
    (tmp_path / "params/two_lags.yaml").write_text((ROOT / "configs/params/two_lags.yaml").read_text())
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "couplnig" in l)
    r = run(hilsim, "run", cfg)
    assert r.returncode == 2
    assert f"{cfg}:{line}:" in r.stderr
    assert "'executive.couplnig': unknown key (did you mean 'coupling'?)" in r.stderr
    assert "terminate" not in r.stderr and "what()" not in r.stderr


def test_missing_config_and_bad_options_exit_2(hilsim: Path, tmp_path: Path) -> None:
    r = run(hilsim, "run", tmp_path / "nope.yaml")
    assert r.returncode == 2
    assert "nope.yaml: cannot open the file" in r.stderr
    r = run(hilsim, "run", ROOT / "configs")  # a folder: a configuration error, not the C++ library's text
    assert r.returncode == 2, r.stderr
    assert f"{ROOT / 'configs'}: is a folder; expected a YAML file" in r.stderr and "basic_filebuf" not in r.stderr
    assert run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "fast").returncode == 2
    assert run(hilsim, "frobnicate").returncode == 2


def test_unwritable_output_folder_is_named(hilsim: Path, tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    r = run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--mode", "afap", "--out", blocker / "sub")
    assert r.returncode == 3
    assert f"cannot write the output folder '{blocker / 'sub'}'" in r.stderr


def test_can_enabled_without_socketcan_says_what_to_do(hilsim: Path, tmp_path: Path) -> None:
    r = run(hilsim, "run", ROOT / "configs/engine_can.yaml", "--can-interface", "hilsimx0", "--duration", "0.01",
            "--out", tmp_path / "out")
    assert r.returncode == 3
    assert "CAN is enabled (can.enabled in" in r.stderr
    if "this kernel has no SocketCAN" in r.stderr:
        assert "tools/vcan_guest.sh" in r.stderr
    else:
        assert "no network interface 'hilsimx0'" in r.stderr
    assert "ip link add dev hilsimx0 type vcan" in r.stderr
    assert "Errno" not in r.stderr


def test_can_bindings_are_checked_before_the_interface(hilsim: Path, tmp_path: Path) -> None:
    """A wrong binding is a configuration error (exit 2) on any host, found before a socket is opened."""
    bindings = (ROOT / "configs/can/engine_bindings.yaml").read_text()
    bindings = bindings.replace("dbc: ../engine.dbc", f"dbc: {ROOT / 'configs/engine.dbc'}")
    (tmp_path / "bindings.yaml").write_text(bindings.replace("Lambda: sensors.lambda", "Lambda: sensors.lamda"))
    cfg = (ROOT / "configs/engine_can.yaml").read_text()
    cfg = cfg.replace("params/engine.yaml", str(ROOT / "configs/params/engine.yaml"))
    (tmp_path / "run.yaml").write_text(cfg.replace("can/engine_bindings.yaml", "bindings.yaml"))
    r = run(hilsim, "run", tmp_path / "run.yaml", "--duration", "0.01", "--out", tmp_path / "out")
    assert r.returncode == 2, r.stderr
    assert f"{tmp_path / 'bindings.yaml'}:" in r.stderr
    assert "'transmit.ENG_Lambda.Lambda': no model output 'sensors.lamda' (did you mean 'sensors.lambda'?)" in r.stderr


def test_sigterm_stops_cleanly_and_the_report_is_still_written(hilsim: Path, tmp_path: Path) -> None:
    import signal
    import time

    proc = subprocess.Popen([hilsim, "run", ROOT / "configs/two_lags.yaml", "--duration", "30", "--out", tmp_path],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 1, err
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["end"] == "stopped"
    assert report["end_reason"] == "stopped by signal"
    assert 500 < report["steps_done"] < 30000
    rows = (tmp_path / "step_timing.csv").read_text().splitlines()
    assert len(rows) == report["steps_done"] + 1
    assert "Run stopped: stopped by signal" in out
    for p in report["partitions"]:
        assert p["turnaround"]["count"] == report["steps_done"]
        assert p["turnaround"]["max_ns"] >= p["execution"]["max_ns"]


def test_report_has_one_entry_per_worker_with_its_partitions(two_lags_run: Path) -> None:
    report = json.loads((two_lags_run / "report.json").read_text())
    assert [w["partitions"] for w in report["workers"]] == [["lag1"], ["lag2"]]
    for w in report["workers"]:
        assert w["execution"]["count"] == 2000
        assert w["wake_latency"]["count"] == 0  # afap


def test_trace_start_and_decimation_shape_outputs_csv(hilsim: Path, tmp_path: Path) -> None:
    (tmp_path / "params").mkdir()
    (tmp_path / "params/two_lags.yaml").write_text((ROOT / "configs/params/two_lags.yaml").read_text())
    cfg = tmp_path / "window.yaml"
    cfg.write_text((ROOT / "configs/two_lags.yaml").read_text() + "trace:\n  start_s: 1.5\n  every_n_steps: 10\n")
    r = run(hilsim, "run", cfg, "--mode", "afap", "--duration", "2", "--out", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    rows = (tmp_path / "out/outputs.csv").read_text().splitlines()[1:]
    times = [float(line.split(",")[0]) for line in rows]
    assert times[0] == pytest.approx(1.5)
    assert times[1] - times[0] == pytest.approx(0.01)
    assert times[-1] == pytest.approx(2.0)  # the end time is on the grid


def test_an_unknown_command_or_option_is_offered_the_closest_one(hilsim: Path) -> None:
    r = run(hilsim, "simulat", "x.fmu")
    assert r.returncode == 2
    assert r.stderr.startswith("hilsim: 'simulat' is not a command (did you mean 'simulate'?); the commands: run,"), r.stderr
    r = run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--durration", "1")
    assert r.returncode == 2
    assert "hilsim run: no option --durration (did you mean '--duration'?)" in r.stderr, r.stderr


def test_save_state_is_checked_before_the_run(hilsim: Path, tmp_path: Path) -> None:
    lags = ROOT / "configs/two_lags.yaml"
    r = run(hilsim, "run", lags, "--duration", "0.1", "--out", tmp_path / "a", "--save-state", tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert f"--save-state {tmp_path}: is a folder; expected a file to write" in r.stderr, r.stderr
    (tmp_path / "file").write_text("")
    r = run(hilsim, "run", lags, "--duration", "0.1", "--out", tmp_path / "b", "--save-state", tmp_path / "file/s.json")
    assert r.returncode == 3, r.stdout + r.stderr
    assert (f"cannot write the output folder '{tmp_path / 'file'}': Not a directory (give --save-state "
            f"{tmp_path / 'file/s.json'} another place)") in r.stderr, r.stderr
    assert not (tmp_path / "b").exists()  # refused before the run made anything
    # A missing folder is made; the relative path reads back the same way through --set.
    r = subprocess.run([hilsim, "run", lags, "--duration", "0.1", "--out", "a", "--save-state", "states/s.json"],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (tmp_path / "states/s.json").is_file()
    r = subprocess.run([hilsim, "run", lags, "--duration", "0.1", "--out", "b", "--set",
                        "run.initial_state=states/s.json"], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_reports_file_names_are_normal(hilsim: Path, tmp_path: Path) -> None:
    r = run(hilsim, "run", ROOT / "configs/scenarios/../two_lags.yaml", "--duration", "0.1", "--out", f"{tmp_path}/")
    assert r.returncode == 0, r.stdout + r.stderr
    assert f": {ROOT / 'configs/two_lags.yaml'}\n" in r.stdout, r.stdout  # not configs/scenarios/../
    assert f"Report: {tmp_path}/report.json, {tmp_path}/outputs.csv" in r.stdout, r.stdout
    assert "//" not in (tmp_path / "report.json").read_text().replace("file://", "")  # the LCM URL's scheme aside


def test_settings_that_do_nothing_are_warned_of(hilsim: Path) -> None:
    r = run(hilsim, "run", ROOT / "configs/two_lags.yaml", "--check", "--set", "partitions.lag1.rtol=1e-6",
            "--can-interface", "can0")
    assert r.returncode == 0, r.stderr
    assert ("warning: --set partitions.lag1.rtol=1e-6: 'partitions.lag1.rtol' does nothing under rk4; it is read by "
            "cvode_bdf, cvode_adams\n") in r.stdout, r.stdout
    assert "warning: --can-interface can0: 'can.interface' does nothing: the CAN bridge is off" in r.stdout, r.stdout
    assert r.stdout.endswith("(with the warnings above)\n"), r.stdout


def test_export_fmu_makes_the_folder_it_writes_into(hilsim: Path, tmp_path: Path) -> None:
    out = tmp_path / "new/folder/lags.fmu"
    r = run(hilsim, "export-fmu", "--model", "two_lags", "--parameters", ROOT / "configs/params/two_lags.yaml", "-o", out)
    assert r.returncode == 0, r.stdout + r.stderr
    assert out.is_file()
    (tmp_path / "file").write_text("")
    r = run(hilsim, "export-fmu", "--model", "two_lags", "--parameters", ROOT / "configs/params/two_lags.yaml",
            "-o", tmp_path / "file/lags.fmu")
    assert r.returncode == 3, r.stdout + r.stderr
    assert f"cannot write the output folder '{tmp_path / 'file'}'" in r.stderr, r.stderr


def test_the_command_lines_choices_are_the_declared_ones(hilsim: Path) -> None:
    """--mode and simulate's --solver list what the configuration declares (run.mode, solver.method), so that the
    two cannot drift apart."""
    reference = run(hilsim, "config-reference").stdout

    def choices(key: str) -> list[str]:  # "| `run.mode` | `realtime` \\| `afap` \\| `lockstep`, `realtime` | ..."
        row = next(line for line in reference.splitlines() if line.startswith(f"| `{key}` |"))
        return re.findall(r"`(\w+)`", row.split(" | ")[1].rsplit(",", 1)[0])

    def listed(command: str, option: str) -> str:
        text = " ".join(run(hilsim, command, "--help").stdout.split())
        return text.split(option, 1)[1].split(" --", 1)[0]

    modes, methods = choices("run.mode"), choices("solver.method")
    assert modes == ["realtime", "afap", "lockstep"] and len(methods) == 5, (modes, methods)
    assert all(m in listed("run", "--mode") for m in modes)
    assert [m for m in modes if m in listed("simulate", "--mode")] == ["realtime", "afap"]  # no controller to step with
    assert all(m in listed("simulate", "--solver") for m in methods)
