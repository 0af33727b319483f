"""What a scenario run leaves in its folder besides the simulator's own
(sim/): scenario.csv, junit.xml, verdict.json, verdict.txt, ecu.log,
scenario.png, the bus as bus.blf and bus.asc, the measurement file run.mf4
and report.html. One function for `ecu-stub scenario` and a campaign's runs."""

from __future__ import annotations

import sys
from pathlib import Path

from ..files.bus_files import write_bus_files
from ..bus.frames import FrameCodec
from ..files.lcm_log import LcmLogError
from ..common.run_folder import RunFolderError
from .recording import units
from .result import RunResult
from .verdict import verdict_table, write_junit, write_verdict_json
from ..plots.scenario import plot_scenario


def write_scenario_files(result: RunResult, codec: FrameCodec, out: Path, plot: bool = True,
                         measurement_files: bool = True) -> list[Path]:
    """`plot`: draw scenario.png and the engine plots (a campaign skips them for passing runs);
    `measurement_files`: write run.mf4 and report.html."""
    (out / "ecu.log").write_text("\n".join(result.ecu_log) + "\n")
    result.recording.write_csv(out / "scenario.csv", units(codec))
    write_junit(result, out / "junit.xml")
    write_verdict_json(result, out / "verdict.json")
    (out / "verdict.txt").write_text(verdict_table(result) + "\n")
    written = [out / "scenario.csv", out / "junit.xml", out / "verdict.json", out / "verdict.txt", out / "ecu.log"]
    if plot and result.recording.rows:
        written.append(plot_scenario(result.recording, result.scenario.name, out / "scenario.png"))
    written += write_bus_files(result.frames, out)
    if not measurement_files or result.report is None:  # a simulator that died left nothing to measure
        return written
    # Imported here: asammdf and pandas take half a minute in the qemu guest, and a campaign's
    # client, which imports this module to hand its runs to the workers, writes no run's files.
    from ..files.mdf_file import write_mdf
    from ..report.page import write_report_page

    try:
        written += [write_mdf(out, codec.path), write_report_page(out, plots=plot)]
    except (RunFolderError, LcmLogError) as e:  # e.g. killed between its report and its trace: the verdict stands
        print(f"ecu-stub: no run.mf4 or report.html: {e}", file=sys.stderr)
    return written
