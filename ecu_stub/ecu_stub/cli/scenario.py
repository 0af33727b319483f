"""ecu-stub scenario: a scenario."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import DBC, HILSIM, REPO, output_dir_left_only_if_used


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("scenario", help="run a closed-loop scenario: simulator, bench, ECU, verdict")
    p.add_argument("scenario", type=Path, help="scenario file (configs/scenarios/*.yaml)")
    p.add_argument("--out", type=Path, help="output folder (default runs/<scenario name>)")
    p.add_argument("--channel", default="vcan0", help="SocketCAN interface (default vcan0)")
    p.add_argument("--dbc", type=Path, default=DBC, help="frame contract (default configs/engine.dbc)")
    p.add_argument("--realtime-factor", type=float, default=1.0,
                   help="slower than real time where the machine cannot keep up (a guest: 0.1)")
    p.add_argument("--hilsim", type=Path, default=HILSIM, help="the simulator binary")
    p.add_argument("--sim-set", action="append", default=[], metavar="KEY=VALUE",
                   help="passed to the simulator as --set (e.g. executive.communication_step_s=1e-4)")
    p.add_argument("--priority", type=int, default=0, choices=range(0, 100), metavar="0-99",
                   help="SCHED_FIFO priority for the bench and ECU (0: leave SCHED_OTHER); above the "
                        "simulator's workers where they share CPUs")
    p.add_argument("--emulated", action="store_true",
                   help="this machine is a guest (tools/vcan_guest.sh: User-Mode Linux or qemu): deadline assertions are reported, not judged")
    p.add_argument("--no-ecu", action="store_true",
                   help="do not run the stub ECU (another controller drives the engine, or none)")
    p.add_argument("--lockstep", action="store_true",
                   help="deterministic and as fast as the machine allows: the simulator in run.mode lockstep, "
                        "the bench and the ECU answering each HIL_Tick (--realtime-factor unused)")
    p.add_argument("--no-measurement-files", action="store_true",
                   help="skip run.mf4 and report.html (a batch whose runs are judged by their verdicts; "
                        "`ecu-stub mdf` and `ecu-stub report` write them later)")
    p.add_argument("--check", action="store_true",
                   help="check the scenario, its faults, its calibration and the simulator config (hilsim run "
                        "--check, with --sim-set) and exit: no folder written, no CAN interface needed")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..bus.frames import FrameCodec
    from ..bus.socketcan import open_bus_or_explain
    from ..common.errors import ConfigError
    from ..scenario.files import write_scenario_files
    from ..scenario.runner import Runner
    from ..scenario.schema import Scenario
    from ..scenario.verdict import verdict_table

    codec = FrameCodec(args.dbc)
    scenario = Scenario.load(args.scenario, codec)
    if not args.hilsim.exists():
        raise ConfigError(f"{args.hilsim}: the simulator is not built (run tools/setup.sh)")
    out = args.out or REPO / "runs" / scenario.file.stem
    runner = Runner.on_socketcan(scenario, codec, out, channel=args.channel, realtime_factor=args.realtime_factor,
                    hilsim=args.hilsim, with_ecu=not args.no_ecu, simulator_settings=tuple(args.sim_set),
                    priority=args.priority, emulated=args.emulated, lockstep=args.lockstep)
    runner.check()  # what the run reads, as `hilsim run --check` does, before any folder or bus
    if args.check:
        print(f"ecu-stub: scenario OK: {scenario.file} (calibration {scenario.calibration}, "
              f"simulator config {scenario.simulator_config})")
        return 0
    with output_dir_left_only_if_used(out):
        open_bus_or_explain(args.channel)
        pace = "in lock-step" if args.lockstep else f"at x{args.realtime_factor:g}"
        print(f"ecu-stub: scenario '{scenario.name}' ({scenario.duration_s:g} s simulated {pace} "
              f"on {args.channel}, {'stub ECU' if not args.no_ecu else 'no ECU from this process'})", flush=True)
        result = runner.run()
    print((out / "sim/stdout.txt").read_text(), end="")
    if result.ecu_log:
        print("ECU log:\n" + "\n".join("  " + line for line in result.ecu_log))
    written = write_scenario_files(result, codec, out, measurement_files=not args.no_measurement_files)
    print(verdict_table(result))
    print("Scenario files: " + ", ".join(str(p) for p in written) + f"; simulator report in {out / 'sim'}")
    return 0 if result.passed else 1
