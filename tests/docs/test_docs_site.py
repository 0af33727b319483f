"""The documentation site and the command lines it shows.

docs/ builds with MkDocs in strict mode (a broken link or anchor, or a page missing from the nav,
fails the build), offline, search index included; and every command line that README.md and the
docs show in their sh blocks names a command that exists with options that command has.
"""

from __future__ import annotations

import functools
import re
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))  # importlib mode: the docs tests' helper, by name
from doc_pages import PAGES, ROOT, shell_lines  # noqa: E402

import pytest  # noqa: E402

MKDOCS = ROOT / ".venv/bin/mkdocs"
ECU_STUB = ROOT / ".venv/bin/ecu-stub"


def build(project: Path, out: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([MKDOCS, "build", "--strict", "--site-dir", out], cwd=project,
                          capture_output=True, text=True, timeout=300)


def test_the_site_builds_in_strict_mode(tmp_path: Path) -> None:
    r = build(ROOT, tmp_path / "site")
    assert r.returncode == 0, r.stdout + r.stderr
    for page in ("index.html", "engine-model.html", "configuration.html", "results.html", "search/search_index.json"):
        assert (tmp_path / "site" / page).is_file(), page
    assert (tmp_path / "site/figures/report_html.png").is_file()  # the figures the pages show


def test_a_broken_link_fails_the_build(tmp_path: Path) -> None:
    """Strictness itself: the same site with one link to a page that does not exist does not build."""
    shutil.copy(ROOT / "mkdocs.yml", tmp_path)
    shutil.copytree(ROOT / "docs", tmp_path / "docs")  # the symlinked figures and results sheet as copies
    page = tmp_path / "docs/solvers.md"
    page.write_text(page.read_text() + "\nSee [the missing page](missing.md).\n")
    r = build(tmp_path, tmp_path / "site")
    assert r.returncode != 0
    assert "missing.md" in r.stdout + r.stderr


@functools.cache
def help_text(program: str, command: str) -> str | None:
    """`program [command] --help`, or None when there is no such command."""
    argv = [str(ROOT / "build/hilsim") if program == "hilsim" else str(ECU_STUB), *([command] if command else []), "--help"]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=60, cwd=ROOT)
    return r.stdout if r.returncode == 0 else None


def problems(line: str) -> list[str]:
    """What is wrong with one shown command line: an unknown command or option, a missing script."""
    words = line.split()
    if words[0].startswith("tools/"):
        return [] if (ROOT / words[0]).is_file() and (ROOT / words[0]).stat().st_mode & 0o111 else [f"no script {words[0]}"]
    program = {"build/hilsim": "hilsim", ".venv/bin/ecu-stub": "ecu-stub", "ecu-stub": "ecu-stub"}.get(words[0])
    if program is None:
        return []  # another program (ip, mkdir, a shell built-in): not ours to check
    command = "" if len(words) < 2 or words[1].startswith("-") else words[1]
    text = help_text(program, command)
    if text is None:
        return [f"{program} has no command '{command}'"]
    options = set(re.findall(r"(?<![\w-])(--?[a-zA-Z][-\w]*)", " ".join(words[2 if command else 1:])))
    return [f"{program} {command}: no option {o}" for o in sorted(options)
            if not re.search(rf"(?<![\w-]){re.escape(o)}(?![\w-])", text)]


def test_the_checker_finds_a_wrong_command_line(hilsim: Path) -> None:
    assert problems("build/hilsim run configs/two_lags.yaml --durration 1") == ["hilsim run: no option --durration"]
    assert problems(".venv/bin/ecu-stub scenrio x.yaml") == ["ecu-stub has no command 'scenrio'"]
    assert problems("tools/no_such.sh") == ["no script tools/no_such.sh"]
    assert problems("build/hilsim run CONFIG.yaml [--duration S] [--mode realtime|afap]") == []


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_command_line_shown_parses(hilsim: Path, page: Path) -> None:
    found = [f"{line}: {p}" for line in shell_lines(page) for p in problems(line)]
    assert not found, "\n".join(found)


def test_every_citation_of_the_engine_page_names_one_of_its_sections() -> None:
    """The sources and configs cite `docs/engine-model.md, "Airpath"` or `engine-model.md Gas`: each such name
    is the start of one of the page's headings (or, for a source such as "LiU VEP", in its text), so a reader
    finds what is cited."""
    page = (ROOT / "docs/engine-model.md").read_text()
    headings = re.findall(r"^## (.+)$", page, re.M)
    files = [*(ROOT / "models").rglob("*.[ch]pp"), ROOT / "configs/params/engine.yaml"]
    cited = {m for f in files for m in re.findall(r'engine-model\.md,? "?([A-Z][A-Za-z]+(?: [a-z][a-z-]+)*)', f.read_text())}
    assert len(cited) >= 8, cited
    for name in cited:
        assert any(h.startswith(name) for h in headings) or f"**{name}" in page or name in " ".join(
            re.findall(r"^## Sources\n(.*)", page, re.M | re.S)), f"cited '{name}', headings {headings}"
