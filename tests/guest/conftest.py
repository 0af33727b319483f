"""The guest harness (tools/vcan_guest.sh) for the tests in this folder: User-Mode Linux where it
boots (one CPU, the host's speed), else qemu TCG."""

from __future__ import annotations

import os
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HARNESS = ROOT / "tools/vcan_guest.sh"

InGuest = Callable[..., subprocess.CompletedProcess[str]]

# The engine's layout on the guest's one CPU: a single worker holds every partition (the CAN I/O
# thread, the bench and the ECU beside it). Relaxed and strict coupling give the same results on
# any layout (tests/cli/test_worker_layout.py), so these runs stand for the host's two-CPU ones.
# Guest commands see it as $HILSIM_ENGINE_ON_ONE_CPU, for `--set` and `--sim-set`.
ENGINE_ON_ONE_CPU = "executive.workers=[{cpu: 0, partitions: [airpath, cyl1, cyl2, cyl3, cyl4]}]"


@pytest.fixture(scope="session")
def in_guest() -> InGuest:
    """Runs a command inside the guest, in the source tree, with vcan0 up. `timeout_s` is a generous
    cap, never a verdict on the guest's speed: hitting it fails naming the suite, the cap and the
    time it ran."""

    def run(*command: object, timeout_s: int = 180, suite: str = "a guest test",
            env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
        start = time.monotonic()
        with subprocess.Popen([HARNESS, "--timeout", str(timeout_s), "--", "env",
                               f"HILSIM_ENGINE_ON_ONE_CPU={ENGINE_ON_ONE_CPU}", *command],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env) as p:
            try:
                out, err = p.communicate(timeout=timeout_s + 120)
            except subprocess.TimeoutExpired:
                p.terminate()  # the harness stops its guest on SIGTERM
                out, err = p.communicate(timeout=60)
                pytest.fail(f"{suite}: the harness outlived its cap of {timeout_s} s by 120 s; it said:\n{err[-4000:]}")
        r = subprocess.CompletedProcess(p.args, p.returncode, out, err)
        elapsed = time.monotonic() - start
        print(f"{suite}: one guest boot, {elapsed:.1f} s wall ({guest_line(r.stderr)})")
        if times := os.environ.get("HILSIM_TEST_TIMES"):  # tools/test.sh's table of suite times
            with open(times, "a") as f:
                f.write(f"{suite}\t{elapsed:.1f}\t{guest_line(r.stderr)}\n")
        if r.returncode == 125 and "did not finish within" in r.stderr:
            pytest.fail(f"{suite}: the guest's cap of {timeout_s} s was hit after {elapsed:.0f} s; the harness said:\n"
                        f"{r.stderr[-4000:]}")
        return r

    return run


def guest_line(stderr: str) -> str:
    """The harness's line that says which guest ran the command."""
    lines = [line for line in stderr.splitlines() if line.startswith("vcan_guest: ran in ")]
    return lines[-1].removeprefix("vcan_guest: ") if lines else "no guest ran it"
