"""The partitioned engine's results do not depend on its worker layout: two pinned workers (the
shipped layout), one worker holding every partition (the one-CPU guest's, tests/guest/), and one
worker per partition give byte-identical outputs under relaxed and strict coupling. So the guest's
one-CPU runs stand for the host's two-CPU ones."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ENGINE = ROOT / "configs/engine_2500rpm.yaml"  # two workers: [airpath, cyl1] and [cyl2, cyl3, cyl4]
PARTITIONS = ("airpath", "cyl1", "cyl2", "cyl3", "cyl4")
LAYOUTS = {  # name: (executive.workers, how many workers)
    "shipped, two workers": (None, 2),
    "one worker, every partition": (f"[{{cpu: -1, partitions: [{', '.join(PARTITIONS)}]}}]", 1),
    "one worker a partition": ("[" + ", ".join(f"{{partitions: [{p}]}}" for p in PARTITIONS) + "]", 5),
}


@pytest.mark.parametrize("coupling", ["relaxed", "strict"])
def test_outputs_are_the_same_on_every_worker_layout(hilsim: Path, tmp_path: Path, coupling: str) -> None:
    outputs = {}
    for name, (workers, count) in LAYOUTS.items():
        out = tmp_path / name.replace(" ", "_").replace(",", "")
        layout = ["--set", f"executive.workers={workers}"] if workers else []
        r = subprocess.run([hilsim, "run", ENGINE, "--mode", "afap", "--duration", "0.2", "--out", out, "--set",
                            "logging.enabled=false", "--set", f"executive.coupling={coupling}", *layout],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stdout + r.stderr
        assert r.stdout.count("Deadline summary, worker ") == count, r.stdout
        # "unpinned", not "on CPU -1", where a layout leaves a worker free to move
        assert (" unpinned (" in r.stdout) == (workers is not None) and "on CPU -1" not in r.stdout, r.stdout
        outputs[name] = (out / "outputs.csv").read_bytes()
    assert len(outputs["shipped, two workers"].splitlines()) > 100
    for name, data in outputs.items():
        assert data == outputs["shipped, two workers"], f"{name} differs from the shipped layout under {coupling} coupling"
