"""The qemu guest harness (tools/vcan_guest.sh): a real kernel with a real vcan0
for the CAN tests on hosts without SocketCAN, as these machines are."""

from __future__ import annotations

import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
InGuest = Callable[..., subprocess.CompletedProcess[str]]  # the fixture in conftest.py


def test_output_exit_code_and_working_folder_come_back(in_guest: InGuest) -> None:
    r = in_guest("sh", "-c", "pwd; echo from-the-guest; ip -details link show vcan0; exit 3")
    assert r.returncode == 3, r.stderr
    assert r.stdout.splitlines()[0] == str(ROOT)
    assert "from-the-guest" in r.stdout
    assert "vcan" in r.stdout and "UP" in r.stdout


def test_the_can_bridge_tests_run_against_a_real_vcan_in_the_guest(in_guest: InGuest) -> None:
    # The whole C++ CAN suite under TCG: past the default 180 s on a loaded host (a fresh-clone run of
    # 2026-12-17), so a budget like the other suites' in the guest.
    r = in_guest("env", f"HILSIM_SOURCE_DIR={ROOT}", ROOT / "build/tests/can_bridge_test", timeout_s=600)
    assert r.returncode == 0, r.stdout + r.stderr
    for test in ("OnARealInterfaceAFrameGoesFromOneSocketToAnother", "EachFrameCarriesTheOutputsOfItsStepOnItsCycle/SocketCAN",
                 "SilentCommandsDriveTheFailSafesAfterTheirTimeout/SocketCAN",
                 "IsCountedAndDrivesTheFailSafe/SocketCANCounterJump"):
        assert re.search(r"\[       OK \] \S*" + re.escape(test), r.stdout), test
    assert "SKIPPED" not in r.stdout  # they ran on the guest's vcan0, not skipped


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
    r = in_guest(sys.executable, "-c", script)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "100 frames ok" in r.stdout
