"""The guest harness (tools/vcan_guest.sh): a real kernel with a real vcan0 for the CAN tests on
hosts without SocketCAN, as these machines are. User-Mode Linux runs every guest test; qemu TCG is
the fallback where UML cannot boot, tested here with a UML kernel that crashes at start."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HARNESS = ROOT / "tools/vcan_guest.sh"
InGuest = Callable[..., subprocess.CompletedProcess[str]]  # the fixture in conftest.py
CHECK = "pwd; echo from-the-guest; ip -details link show vcan0; mount; echo guest=$HILSIM_IN_GUEST cpus=$(nproc); exit 3"


def test_output_exit_code_and_working_folder_come_back(in_guest: InGuest) -> None:
    r = in_guest("sh", "-c", CHECK, suite="harness")
    assert r.returncode == 3, r.stderr
    assert r.stdout.splitlines()[0] == str(ROOT)
    assert "from-the-guest" in r.stdout
    assert "vcan" in r.stdout and "UP" in r.stdout
    assert re.search(r"^\S+ on /dev/shm type tmpfs", r.stdout, re.M), r.stdout
    # auto takes UML where it boots (it does on the machines this project is tested on), else qemu, saying why.
    if "vcan_guest: ran in User-Mode Linux" in r.stderr:
        assert "guest=uml cpus=1" in r.stdout, r.stdout + r.stderr
    else:
        assert "guest=qemu cpus=2" in r.stdout and "User-Mode Linux did" in r.stderr, r.stdout + r.stderr


def test_where_uml_cannot_boot_the_command_runs_in_qemu_and_the_probe_remembers(in_guest: InGuest,
                                                                               tmp_path: Path) -> None:
    crashing = tmp_path / "linux.uml"
    tries = tmp_path / "tries"
    crashing.write_text(f"#!/bin/sh\necho tried >> {tries}\n"
                        "echo 'Kernel panic - not syncing: a stand-in for a UML that cannot start here'\nexit 1\n")
    crashing.chmod(0o755)
    env = {**os.environ, "HILSIM_GUEST_UML": str(crashing)}
    env.pop("HILSIM_GUEST", None)
    r = in_guest("sh", "-c", CHECK, timeout_s=600, suite="qemu fallback", env=env)
    probe = re.search(r"falling back to qemu TCG \(remembered in (\S+)\)", r.stderr)
    try:
        assert r.returncode == 3, r.stdout + r.stderr
        assert "vcan_guest: User-Mode Linux could not boot here; its console:" in r.stderr, r.stderr
        assert "a stand-in for a UML that cannot start here" in r.stderr  # its console, shown
        assert probe, r.stderr
        assert "vcan_guest: ran in qemu TCG (2 CPUs, emulated)" in r.stderr, r.stderr
        assert r.stdout.splitlines()[0] == str(ROOT)
        assert "vcan" in r.stdout and "UP" in r.stdout and "guest=qemu cpus=2" in r.stdout, r.stdout
        assert re.search(r"^\S+ on /dev/shm type tmpfs", r.stdout, re.M), r.stdout
        assert Path(probe.group(1)).read_text().startswith(f"failed {crashing}")
        # Remembered: the next auto run goes to qemu without trying that UML again.
        again = in_guest("sh", "-c", "echo guest=$HILSIM_IN_GUEST", timeout_s=600, suite="qemu, remembered", env=env)
        assert again.returncode == 0 and "guest=qemu" in again.stdout, again.stdout + again.stderr
        assert f"User-Mode Linux did not boot on this machine ({probe.group(1)}); using qemu TCG" in again.stderr
        assert tries.read_text() == "tried\n"  # once, by the first run
    finally:
        if probe:
            Path(probe.group(1)).unlink(missing_ok=True)


def test_a_guest_that_is_asked_for_by_name_and_cannot_boot_is_exit_125(tmp_path: Path) -> None:
    env = {**os.environ, "HILSIM_GUEST_UML": str(tmp_path / "no-such-uml")}
    r = subprocess.run([HARNESS, "--guest", "uml", "--", "true"], capture_output=True, text=True, timeout=120,
                       cwd=ROOT, env=env)
    assert r.returncode == 125, r.stderr
    assert f"{tmp_path / 'no-such-uml'} is missing: run tools/setup.sh (user-mode-linux)" in r.stderr, r.stderr
    r = subprocess.run([HARNESS, "--guest", "kvm", "--", "true"], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert r.returncode == 125
    assert "unknown guest 'kvm' (from --guest or HILSIM_GUEST): expected auto, uml or qemu" in r.stderr, r.stderr


def test_a_command_past_its_cap_is_ended_and_said() -> None:
    r = subprocess.run([HARNESS, "--timeout", "5", "--", "sleep", "60"], capture_output=True, text=True, timeout=120,
                       cwd=ROOT)
    assert r.returncode == 125
    assert "vcan_guest: the guest did not finish within 5 s" in r.stderr, r.stderr


def test_the_can_bridge_tests_run_against_a_real_vcan_in_the_guest(in_guest: InGuest) -> None:
    r = in_guest("env", f"HILSIM_SOURCE_DIR={ROOT}", ROOT / "build/tests/can_bridge_test", timeout_s=600,
                 suite="C++ CAN suite")
    assert r.returncode == 0, r.stdout + r.stderr
    for test in ("OnARealInterfaceAFrameGoesFromOneSocketToAnother", "EachFrameCarriesTheOutputsOfItsStepOnItsCycle/SocketCAN",
                 "SilentCommandsDriveTheFailSafesAfterTheirTimeout/SocketCAN",
                 "IsCountedAndDrivesTheFailSafe/SocketCANCounterJump"):
        assert re.search(r"\[       OK \] \S*" + re.escape(test), r.stdout), test
    # They ran on the guest's vcan0, not skipped; only a test that needs two CPUs (a config check the
    # host's ctest runs, no SocketCAN in it) skips on the guest's one.
    skipped = set(re.findall(r"^\[  SKIPPED \] (\S+\.\S+)", r.stdout, re.M))  # test names, not the count line
    assert skipped <= {"CanSetup.InLockStepTheIoThreadTakesWorkerZerosCpuUnlessItHasOneOfItsOwn"}, skipped
    assert "no SocketCAN" not in r.stdout


def test_python_can_carries_frames_on_the_guests_vcan(in_guest: InGuest) -> None:
    script = (
        "import can\n"
        "with can.Bus(interface='socketcan', channel='vcan0') as a, can.Bus(interface='socketcan', channel='vcan0') as b:\n"
        "    for i in range(100):\n"
        "        a.send(can.Message(arbitration_id=0x100 + i, data=[i, 255 - i], is_extended_id=False))\n"
        "    got = [b.recv(timeout=1.0) for _ in range(100)]\n"
        "    assert all(m is not None for m in got), 'frames lost'\n"
        "    assert [m.arbitration_id for m in got] == [0x100 + i for i in range(100)]\n"
        "    assert [list(m.data) for m in got] == [[i, 255 - i] for i in range(100)]\n"
        "print('100 frames ok')\n"
    )
    r = in_guest(sys.executable, "-c", script, suite="python-can")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "100 frames ok" in r.stdout
