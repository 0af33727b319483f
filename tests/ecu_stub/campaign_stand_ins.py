"""Stand-in campaign runs for test_campaign.py's fan-out tests (a real run needs a vcan:
tests/guest/test_campaign_guest.py runs those). A module of its own so that the
LocalCluster's worker processes import it by name."""

from __future__ import annotations

import os
import time
from pathlib import Path

from ecu_stub.campaign.spec import RunSpec
from ecu_stub.campaign.run import FAIL, PASS, RunRecord


def stand_in(spec: RunSpec) -> RunRecord:
    """By the spark offset: 2.0 kills its worker after 1 s, 1.0 fails, any other passes after offset x 0.4 s."""
    offset = spec.variation.get("ecu.spark.offset_deg", 0.0)
    Path(spec.folder).parent.mkdir(parents=True, exist_ok=True)
    with Path(spec.folder).with_suffix(".attempts").open("a") as f:  # each try of the run
        f.write("x")
    import dask  # the worker process's settings, as its run sees them
    Path(spec.folder).with_suffix(".profiler").write_text(str(dask.config.get("distributed.worker.profile.enabled")))
    if offset == 2.0:
        time.sleep(1.0)  # dies during its run, as a worker killed for memory would
        os._exit(7)
    time.sleep(offset * 0.4)
    failed = offset == 1.0
    outcome = {"name": "lambda in band", "passed": not failed, "detail": "d", "judged": True, "value": 1.0 + spec.index}
    return RunRecord(spec.run_id, spec.inputs_hash, FAIL if failed else PASS, 0.1, "lambda in band: d" if failed else "",
                     [outcome], host="h")
