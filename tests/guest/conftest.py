"""The qemu guest harness (tools/vcan_guest.sh) for the tests in this folder."""

from __future__ import annotations

import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HARNESS = ROOT / "tools/vcan_guest.sh"

InGuest = Callable[..., subprocess.CompletedProcess[str]]


@pytest.fixture(scope="session")
def in_guest() -> InGuest:
    """Runs a command inside the guest, in the source tree, with vcan0 up."""

    def run(*command: object, timeout_s: int = 180) -> subprocess.CompletedProcess[str]:
        return subprocess.run([HARNESS, "--timeout", str(timeout_s), "--", *command], capture_output=True, text=True,
                              timeout=timeout_s + 60, cwd=ROOT)

    return run
