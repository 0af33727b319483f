"""Shared fixtures: the built hilsim binary, real run folders, headless Chromium."""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
_kept_loggers: list[object] = []


@pytest.fixture(autouse=True)
def fmpy_logger_proxy_kept_alive() -> Iterator[None]:
    """FMPy's FMI 2 logger proxy (fmpy/logging, which formats the variadic message) holds one callback
    for the whole process: a call given `logger=` points it at a callback freed when that call returns,
    and the next FMU logging through FMPy's default callbacks then calls freed memory (a crash in
    logMessage that depends on test order). After each test it points at a callback that lives on."""
    yield
    fmi2 = sys.modules.get("fmpy.fmi2")
    if fmi2 is None:
        return
    from fmpy.logging import addLoggerProxy

    keeper = fmi2.fmi2CallbackFunctions()
    keeper.logger = fmi2.fmi2CallbackLoggerTYPE(fmi2.printLogMessage)
    _kept_loggers.append(keeper)  # the proxy keeps a pointer into it
    addLoggerProxy(ctypes.byref(keeper))


@pytest.fixture(scope="session")
def hilsim() -> Path:
    path = Path(os.environ.get("HILSIM_BUILD_DIR", ROOT / "build")) / "hilsim"
    if not path.exists():
        pytest.fail(f"{path} is not built: run tools/setup.sh")
    return path


def run_folder(hilsim: Path, factory: pytest.TempPathFactory, name: str, config: str, *args: str) -> Path:
    """A run of `config` (relative to the source tree) into a fresh folder."""
    out = factory.mktemp(name)
    subprocess.run([hilsim, "run", ROOT / config, *args, "--out", out], check=True, capture_output=True, text=True)
    return out


@pytest.fixture(scope="session")
def two_lags_run(hilsim: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2 s as-fast-as-possible run of the default configuration."""
    return run_folder(hilsim, tmp_path_factory, "two_lags", "configs/two_lags.yaml", "--mode", "afap", "--duration", "2")


@pytest.fixture(scope="session")
def engine_run(hilsim: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """0.2 s (four cycles) of the partitioned engine at 2500 rpm, as fast as possible."""
    return run_folder(hilsim, tmp_path_factory, "engine", "configs/engine_2500rpm.yaml", "--duration", "0.2")


@pytest.fixture(scope="session")
def two_lags_realtime_run(hilsim: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """0.1 s of the default configuration in real time: releases, deadlines."""
    return run_folder(hilsim, tmp_path_factory, "two_lags_realtime", "configs/two_lags.yaml", "--duration", "0.1")


@pytest.fixture()
def render(tmp_path: Path) -> Callable[[Path], tuple[np.ndarray, str]]:
    """A page as headless Chromium (Debian's package) draws it: the pixels of
    a screenshot and the DOM after its scripts ran. Flags as for a machine
    without a network: no sandbox (root), no GPU, no background connections."""
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.fail("chromium is not installed: run tools/setup.sh (Debian package chromium)")
    flags = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={tmp_path / 'chromium-profile'}", "--window-size=1280,1600"]

    def draw(page: Path) -> tuple[np.ndarray, str]:
        import matplotlib.image

        shot = tmp_path / f"{page.stem}.png"
        subprocess.run([*flags, f"--screenshot={shot}", page.as_uri()], check=True, capture_output=True, timeout=120)
        dom = subprocess.run([*flags, "--dump-dom", page.as_uri()], check=True, capture_output=True, text=True,
                             timeout=120).stdout
        return matplotlib.image.imread(shot), dom

    return draw
