"""The benchmark scripts as programs: their help, and what they write."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "bench"


def tree_state() -> dict[str, int]:
    """Every file of the working tree that git would see (tracked, or untracked
    and not ignored), with its modification time: a rewrite with the same
    bytes counts too."""
    files = subprocess.run(["git", "-C", ROOT, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                           check=True, capture_output=True, text=True).stdout.split("\0")
    return {f: (ROOT / f).stat().st_mtime_ns for f in files if f and (ROOT / f).exists()}


def load_script(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def test_paper_experiments_no_write_writes_nothing_in_the_tree(hilsim: Path) -> None:
    """Experiment 1 (about a second) draws a figure: with --no-write it is
    neither written under bench/figures/ nor linked into bench/results.md."""
    before = tree_state()
    r = subprocess.run([sys.executable, BENCH / "paper_experiments.py", "--only", "1", "--no-write"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr
    assert "Experiment 1" in r.stdout and "wrote" not in r.stdout
    assert tree_state() == before


def test_paper_experiments_writes_its_figures_and_section_when_asked(
        hilsim: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    script = load_script("paper_experiments")
    monkeypatch.setattr(script, "FIGURES", tmp_path / "figures")
    monkeypatch.setattr(script, "RESULTS", tmp_path / "results.md")
    assert script.main(["--only", "1", "--no-write"]) == 0
    assert list(tmp_path.iterdir()) == []
    assert script.main(["--only", "1"]) == 0
    assert (tmp_path / "figures/paper_exp1_lags.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    results = (tmp_path / "results.md").read_text()
    assert script.BEGIN in results and "![paper_exp1_lags](figures/paper_exp1_lags.png)" in results
    assert "Command: `bench/paper_experiments.py --only 1`" in results
    assert f"wrote {tmp_path / 'results.md'}" in capsys.readouterr().out


def test_paper_experiments_no_write_links_no_figure(hilsim: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    """With --no-write the figure is not written: the printed section must not link it."""
    script = load_script("paper_experiments")
    monkeypatch.setattr(script, "FIGURES", tmp_path / "figures")
    monkeypatch.setattr(script, "RESULTS", tmp_path / "results.md")
    assert script.main(["--only", "1", "--no-write"]) == 0
    out = capsys.readouterr().out
    assert "Experiment 1" in out and "](figures/" not in out
    assert "paper_exp1_lags: not written (--no-write)" in out


def test_the_multicore_text_speaks_of_the_machine() -> None:
    script = load_script("paper_experiments")
    assert script.multicore_note(2) == ("This script measures 1 and 2 cores; the paper's 4- and 5-core figures need "
                                        "a machine with at least 5 cores (this one has 2).")
    assert "lent to this task" not in (BENCH / "paper_experiments.py").read_text()


def test_logging_overhead_help_is_the_whole_description() -> None:
    r = subprocess.run([sys.executable, BENCH / "logging_overhead.py", "--help"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    # the docstring's last sentence, whole, and the usage once (argparse's, not the docstring's)
    assert "logger drains at the end: rings for the whole run, only the push cost)." in r.stdout
    assert r.stdout.count("usage:") == 1 and "Usage:" not in r.stdout
    assert "runs with logging off and on each, alternated" in r.stdout


def test_paper_experiments_only_replaces_the_experiments_it_ran(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """--only rt must not drop experiments 1-5 from results.md: each keeps its figures and machine line."""
    script = load_script("paper_experiments")
    monkeypatch.setattr(script, "FIGURES", tmp_path / "figures")
    monkeypatch.setattr(script, "RESULTS", tmp_path / "results.md")
    (tmp_path / "results.md").write_text(
        "# Benchmark results\n\nintro\n\n" + script.BEGIN + "\n## The seed paper's experiments\n\n"
        "Machine: old VM. Command: `bench/paper_experiments.py`.\n\n### Experiment 1: lags\n\nold figures 1\n\n"
        "### Real-time headline\n\nold rt\n" + script.END + "\n\n## After\n\nkept\n")
    fresh = script.Section("Real-time headline")
    fresh.add("new rt", "")
    script.write_results([fresh], "bench/paper_experiments.py --only rt", "Machine: new VM.")
    text = (tmp_path / "results.md").read_text()
    assert text.startswith("# Benchmark results\n\nintro\n\n") and text.endswith("## After\n\nkept\n")
    one, rt = text.split("### Experiment 1: lags")[1], text.split("### Real-time headline")[1]
    assert "Machine: old VM." in one.split("###")[0] and "old figures 1" in one.split("###")[0]
    assert "Machine: new VM. Command: `bench/paper_experiments.py --only rt`." in rt and "new rt" in rt
    assert "old rt" not in text
    assert text.index("### Experiment 1") < text.index("### Real-time headline")  # the order stays
