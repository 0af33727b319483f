"""docs/parameters.md's reference is what `hilsim parameter-reference` prints from the components'
parameter declarations, and each shipped parameter file gives the declared units."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))  # importlib mode: the docs tests' helper, by name
from doc_pages import ROOT, between_markers  # noqa: E402

import yaml  # noqa: E402


def reference_table() -> str:
    return between_markers(ROOT / "docs/parameters.md", "parameter-reference")


def declared_units() -> dict[str, str]:
    return {line.split("`")[1]: line.split(" | ")[1] for line in reference_table().splitlines()
            if line.startswith("| `")}


def leaves(tree: dict, prefix: str = "") -> dict[str, dict]:
    out: dict[str, dict] = {}
    for key, value in tree.items():
        if "value" in value:
            out[prefix + key] = value
        else:
            out.update(leaves(value, f"{prefix}{key}."))
    return out


def test_the_reference_is_the_declarations(hilsim: Path) -> None:
    printed = subprocess.run([hilsim, "parameter-reference"], capture_output=True, text=True, timeout=30,
                             check=True).stdout
    assert reference_table() == printed, (
        "docs/parameters.md's reference differs from the declarations: paste the output of "
        "`build/hilsim parameter-reference` between its parameter-reference markers")


def test_every_shipped_parameter_is_declared_in_its_unit() -> None:
    units = declared_units()
    for file in sorted((ROOT / "configs/params").glob("*.yaml")):
        for key, leaf in leaves(yaml.safe_load(file.read_text())).items():
            assert key in units, f"{file.name}: {key} is declared by no component"
            assert str(leaf["unit"]) == units[key], f"{file.name}: {key} in {leaf['unit']}, declared {units[key]}"


def test_a_parameter_in_other_units_is_refused_naming_file_line_and_both_units(hilsim: Path,
                                                                               tmp_path: Path) -> None:
    params = tmp_path / "lags.yaml"
    params.write_text((ROOT / "configs/params/two_lags.yaml").read_text().replace(
        "tau_s: {value: 0.5, unit: s,", "tau_s: {value: 500, unit: ms,", 1))
    config = tmp_path / "run.yaml"
    config.write_text((ROOT / "configs/two_lags.yaml").read_text().replace("params/two_lags.yaml", str(params)))
    r = subprocess.run([hilsim, "run", str(config), "--out", str(tmp_path / "out")], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2, r.stderr
    line = next(n for n, text in enumerate(params.read_text().splitlines(), 1) if "500" in text)
    assert f"{params}:{line}:" in r.stderr
    assert "parameter 'lag1.tau_s' is in 'ms', expected 's' (hilsim converts no units)" in r.stderr
