"""docs/configuration.md's reference is what `hilsim config-reference` prints from the declarations."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))  # importlib mode: the docs tests' helper, by name
from doc_pages import ROOT, between_markers  # noqa: E402

import yaml  # noqa: E402


def reference_table() -> str:
    return between_markers(ROOT / "docs/configuration.md", "config-reference")


def test_the_reference_is_the_declarations(hilsim: Path) -> None:
    printed = subprocess.run([hilsim, "config-reference"], capture_output=True, text=True, timeout=30, check=True).stdout
    assert reference_table() == printed, (
        "docs/configuration.md's reference differs from the declarations: paste the output of "
        "`build/hilsim config-reference` between its config-reference markers")


def test_every_key_of_the_shipped_configs_is_in_the_reference() -> None:
    """Each key a shipped config uses is a declared one (or below a declared pattern)."""
    rows = {line.split("`")[1] for line in reference_table().splitlines() if line.startswith("| `")}
    patterns = {r.split(".<")[0] for r in rows if ".<" in r}
    for config in sorted((ROOT / "configs").glob("*.yaml")):
        tree = yaml.safe_load(config.read_text()) or {}
        for section, keys in tree.items():
            for key in keys or {}:
                dotted = f"{section}.{key}"
                assert dotted in rows or section in patterns or dotted in patterns, f"{config.name}: {dotted}"
