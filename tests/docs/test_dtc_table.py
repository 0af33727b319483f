"""docs/diagnostics.md's table of the DTCs is what ecu_stub's declarations (ecu/dtcs.py) print with
the shipped calibration."""

from __future__ import annotations

from ecu_stub.ecu.calibration import Calibration
from ecu_stub.ecu.dtcs import CODES, dtc_table

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))  # importlib mode: the docs tests' helper, by name
from doc_pages import ROOT, between_markers  # noqa: E402


def documented_table() -> str:
    return between_markers(ROOT / "docs/diagnostics.md", "dtc-table")


def test_the_dtc_table_is_the_declarations() -> None:
    cal = Calibration.load(ROOT / "configs/ecu/ecu_stub.yaml")
    assert documented_table() == dtc_table(cal.diagnostics, cal), (
        "docs/diagnostics.md's DTC table differs from ecu_stub/ecu_stub/ecu/dtcs.py: paste dtc_table's output "
        "between its dtc-table markers")


def test_the_table_has_every_code_in_its_bit_order() -> None:
    rows = [line for line in documented_table().splitlines() if line.startswith("| ") and line[2].isupper()]
    assert [r.split("|")[1].strip() for r in rows] == [f"{code} ({bit})" for bit, code in enumerate(CODES)]
