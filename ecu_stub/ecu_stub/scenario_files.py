"""What a scenario run leaves in its folder besides the simulator's own
(sim/): scenario.csv, junit.xml, verdict.json, verdict.txt, ecu.log and
scenario.png. One function for `ecu-stub scenario` and a campaign's runs."""

from __future__ import annotations

from pathlib import Path

from .frames import FrameCodec
from .scenario import RunResult, units, verdict_table, write_junit, write_verdict_json
from .scenario_plots import plot_scenario


def write_scenario_files(result: RunResult, codec: FrameCodec, out: Path, plot: bool = True) -> list[Path]:
    (out / "ecu.log").write_text("\n".join(result.ecu_log) + "\n")
    result.recording.write_csv(out / "scenario.csv", units(codec))
    write_junit(result, out / "junit.xml")
    write_verdict_json(result, out / "verdict.json")
    (out / "verdict.txt").write_text(verdict_table(result) + "\n")
    written = [out / "scenario.csv", out / "junit.xml", out / "verdict.json", out / "verdict.txt", out / "ecu.log"]
    if plot and result.recording.rows:
        written.append(plot_scenario(result.recording, result.scenario.name, out / "scenario.png"))
    return written
