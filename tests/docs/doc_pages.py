"""What the docs tests read from README.md and docs/: the pages, the text a generator keeps between
its markers, and the command lines of the sh blocks."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def between_markers(page: Path, name: str) -> str:
    """The lines between `<!-- NAME: ... -->` and `<!-- NAME:end -->`."""
    text = page.read_text()
    start = text.index("\n", text.index(f"<!-- {name}:")) + 1
    return text[start:text.index(f"<!-- {name}:end -->")]


def shell_lines(*pages: Path) -> list[str]:
    """The command lines of the pages' sh blocks: comments cut off, indented synopsis lines joined to
    the command they continue."""
    lines: list[str] = []
    for page in pages:
        for block in re.findall(r"^```sh\n(.*?)^```", page.read_text(), re.M | re.S):
            for raw in block.splitlines():
                line = raw.split(" #")[0].rstrip()
                if not line.strip():
                    continue
                if raw[:1].isspace() and lines:
                    lines[-1] += " " + line.strip()
                else:
                    lines.append(line.rstrip("\\").strip())
    return lines
