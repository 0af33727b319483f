"""The command examples of README.md and docs/ as a newcomer types them, in order, from the source tree."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))  # importlib mode: the docs tests' helper, by name
from doc_pages import PAGES, ROOT, shell_lines  # noqa: E402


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
