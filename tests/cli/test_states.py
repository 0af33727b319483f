"""The warm states the shipped scenarios start from (configs/states/) are what tools/make_states.sh
makes from today's model and parameters: a model change that moves the operating point fails here,
asking for the states to be made again."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "configs/states/engine_2500rpm_part_load.json"


def test_the_shipped_warm_state_is_what_make_states_makes(hilsim: Path, tmp_path: Path) -> None:
    r = subprocess.run([ROOT / "tools/make_states.sh", tmp_path], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    made, shipped = (json.loads(p.read_text()) for p in (tmp_path / SHIPPED.name, SHIPPED))
    stale = f"{SHIPPED} is stale: run tools/make_states.sh and commit it"
    assert {k: v for k, v in made.items() if k != "partitions"} == \
        {k: v for k, v in shipped.items() if k != "partitions"}, stale
    assert [p["name"] for p in made["partitions"]] == [p["name"] for p in shipped["partitions"]], stale
    for m, s in zip(made["partitions"], shipped["partitions"]):
        assert m["indicator_sides"] == s["indicator_sides"], (m["name"], stale)
        for key in ("x", "last_integrals", "y_last_step"):
            # Within 1e-6: the same operating point, whatever the last bits of libm on this machine.
            np.testing.assert_allclose(m[key], s[key], rtol=1e-6, atol=1e-12, err_msg=f"{m['name']}.{key}: {stale}")
