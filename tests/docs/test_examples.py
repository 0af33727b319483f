"""The command examples of README.md and docs/ as a newcomer types them, in order, from the source tree."""

from __future__ import annotations

import re
import shlex
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def shell_lines(*pages: Path) -> list[str]:
    """Every line of the pages' sh blocks, its comment cut off."""
    blocks = [b for page in pages for b in re.findall(r"^```sh\n(.*?)^```", page.read_text(), re.M | re.S)]
    return [line.split("  #")[0].strip() for block in blocks for line in block.splitlines()]


def test_the_run_the_tool_examples_read_comes_before_them(hilsim: Path, tmp_path: Path) -> None:
    lines = [line for line in shell_lines(ROOT / "docs/running.md") if "runs/two_lags" in line or "configs/two_lags.yaml" in line]
    first = lines[0]
    assert first.startswith("build/hilsim run configs/two_lags.yaml"), first
    assert all("ecu-stub" in line for line in lines[1:]) and len(lines) == 7, lines
    # The command as written, shortened, from a fresh working folder: it makes runs/two_lags there.
    argv = shlex.split(first)
    subprocess.run([hilsim, *argv[1:2], ROOT / argv[2], *argv[3:], "--mode", "afap", "--duration", "0.01"],
                   cwd=tmp_path, check=True, capture_output=True)
    assert (tmp_path / "runs/two_lags/report.json").is_file()


def test_the_examples_write_only_where_git_ignores_it() -> None:
    """-o and --out of the examples (not the [optional] placeholders): under runs/ or another ignored folder."""
    outputs = [m for line in shell_lines(*PAGES)
               for m in re.findall(r"(?:^|\s)(?:-o|--out)\s+(\S+)", re.sub(r"\[[^\]]*\]", "", line))]
    assert len(outputs) >= 6, outputs
    for path in outputs:
        r = subprocess.run(["git", "-C", ROOT, "check-ignore", "-q", "--no-index", path])
        assert r.returncode == 0, f"the docs write {path}, which git does not ignore"
