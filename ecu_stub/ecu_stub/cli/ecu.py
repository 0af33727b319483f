"""ecu-stub ecu: the ECU."""

from __future__ import annotations

import argparse
import signal
from pathlib import Path

from .common import DBC, REPO


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ecu", help="run the emulated ECU on a CAN interface until stopped")
    p.add_argument("--channel", default="vcan0", help="SocketCAN interface (default vcan0)")
    p.add_argument("--dbc", type=Path, default=DBC, help="frame contract (default configs/engine.dbc)")
    p.add_argument("--calibration", type=Path, default=REPO / "configs/ecu/ecu_stub.yaml",
                   help="ECU calibration (default configs/ecu/ecu_stub.yaml)")
    p.add_argument("--realtime-factor", type=float, default=1.0,
                   help="the simulator's real-time factor: the ECU's tasks run in simulated time")
    p.add_argument("--duration", type=float, default=0.0,
                   help="wall seconds to run (default: until Ctrl-C or SIGTERM)")
    p.add_argument("--priority", type=int, default=0, choices=range(0, 100), metavar="0-99",
                   help="SCHED_FIFO priority (0: leave SCHED_OTHER)")
    p.add_argument("--lockstep", action="store_true",
                   help="run the task on each HIL_Tick (a simulator in run.mode lockstep), not on the clock")
    p.add_argument("--warm-engine", action="store_true",
                   help="the simulator starts from a saved, settled state (run.initial_state): start the "
                        "wall-film estimate in balance, not empty")
    p.add_argument("--check", action="store_true",
                   help="check the calibration and the DBC and exit (no CAN interface needed)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import time

    import can

    from ..bus.frames import FrameCodec
    from ..bus.lockstep import TickClock
    from ..bus.socketcan import open_bus_or_explain
    from ..bus.tasks import raise_to_fifo, run_on_ticks, run_periodic
    from ..ecu.calibration import Calibration
    from ..ecu.node import EcuNode

    cal = Calibration.load(args.calibration)
    codec = FrameCodec(args.dbc)
    if args.check:
        print(f"ecu-stub: ECU OK: calibration {args.calibration}, frames of {args.dbc}")
        return 0
    open_bus_or_explain(args.channel)
    stop = [False]
    signal.signal(signal.SIGTERM, lambda *_: stop.__setitem__(0, True))
    if args.priority:
        print(f"ecu-stub: {raise_to_fifo(args.priority)}", flush=True)
    with can.Bus(interface="socketcan", channel=args.channel) as bus:
        ticks = TickClock(can.Bus(interface="socketcan", channel=args.channel), codec) if args.lockstep else None
        node = EcuNode(bus, codec, cal, args.realtime_factor, lambda line: print(f"ecu-stub: {line}", flush=True),
                       lockstep=args.lockstep, warm_engine=args.warm_engine,
                       sim_clock=(lambda: ticks.t_s) if ticks is not None else lambda: 0.0)
        end = time.monotonic() + args.duration if args.duration else float("inf")
        done = lambda: stop[0] or time.monotonic() > end  # noqa: E731
        try:
            if ticks is not None:
                print(f"ecu-stub: ECU on {args.channel}, lock-step: its task answers each HIL_Tick", flush=True)
                try:
                    run_on_ticks([node.step], ticks, done)
                finally:
                    ticks.close()
            else:
                print(f"ecu-stub: ECU on {args.channel}, task every {cal.period_s * 1e3:g} ms simulated "
                      f"(x{args.realtime_factor:g}), waiting for engine frames", flush=True)
                run_periodic([node.step], cal.period_s / args.realtime_factor, done)
        except KeyboardInterrupt:
            pass
    return 0
