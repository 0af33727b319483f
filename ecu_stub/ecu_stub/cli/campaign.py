"""ecu-stub campaign: a campaign."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .common import DBC, HILSIM, REPO, count, output_dir_left_only_if_used


def add(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("campaign", help="many lock-step scenario runs over a grid of variations, on Dask: "
                                        "campaign.csv, junit.xml, campaign.png")
    p.add_argument("campaign", type=Path, help="campaign file (configs/campaigns/*.yaml)")
    p.add_argument("--out", type=Path, help="output folder (default runs/campaigns/<campaign file name>); "
                                            "runs already there with the same inputs are skipped")
    p.add_argument("--workers", type=_at_least_one, metavar="N",
                   help="local Dask worker processes (default: this machine's CPUs / cpus_per_run)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="an existing Dask scheduler (tcp://HOST:8786) instead of a local cluster; its workers "
                        "need this checkout at the same path, root for the vcan, and --out on a shared file system")
    p.add_argument("--emulated", action="store_true",
                   help="the workers run in a guest (tools/vcan_guest.sh): deadline assertions reported, not judged")
    p.add_argument("--list", action="store_true", help="print the runs (done or to do) and exit")
    p.add_argument("--dbc", type=Path, default=DBC, help="frame contract (default configs/engine.dbc)")
    p.add_argument("--hilsim", type=Path, default=HILSIM, help="the simulator binary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..common.errors import ConfigError

    if not args.hilsim.exists():
        raise ConfigError(f"{args.hilsim}: the simulator is not built (run tools/setup.sh)")
    with output_dir_left_only_if_used(args.out or REPO / "runs/campaigns" / args.campaign.stem) as out:
        return _run_campaign(args, out)


def _run_campaign(args: argparse.Namespace, out: Path) -> int:
    from ..bus.frames import FrameCodec
    from ..bus.socketcan import socketcan_or_explain
    from ..campaign.fan_out import fan_out, finished
    from ..campaign.results import plot, write_csv, write_junit
    from ..campaign.spec import load_campaign

    try:
        campaign = load_campaign(args.campaign, FrameCodec(args.dbc), out=out, hilsim=args.hilsim, dbc=args.dbc,
                                 emulated=args.emulated)
    except KeyboardInterrupt:
        print("ecu-stub: interrupted while checking the campaign; nothing ran", file=sys.stderr)
        return 130
    kept = {s.run_id: r for s in campaign.runs if (r := finished(s)) is not None}
    todo = [s for s in campaign.runs if s.run_id not in kept]
    if args.list:
        for s in campaign.runs:
            what = ", ".join(f"{k}={v}" for k, v in s.variation.items()) or "as written"
            print(f"{s.index:3d}  {s.run_id}  {'done ' if s.run_id in kept else 'to do'}  {what}")
    if not args.scheduler and not args.list:
        # The local workers make each run's vcan on this machine (campaign/run.py): fail once, here.
        socketcan_or_explain("tools/campaign.sh runs the campaign inside the guest harness, with its Dask cluster "
                              "there; or give --scheduler of a cluster whose hosts have SocketCAN").close()
        from ..campaign.run import vcan

        with vcan("hcampcheck"):  # RunError: exit 3, with what the workers need
            pass
    workers = args.workers or max(1, (os.cpu_count() or 1) // campaign.runs[0].cpus_per_run)
    where = f"on the scheduler at {args.scheduler}" if args.scheduler else f"on {count(workers, 'local Dask worker')}"
    print(f"ecu-stub: campaign '{campaign.name}': {count(len(campaign.runs), 'run')}, {len(kept)} already done with "
          f"the same inputs, {len(todo)} to run {where}; results in {out}", flush=True)
    if args.list:
        return 0
    new, interrupted = fan_out(todo, scheduler=args.scheduler, workers=workers)
    records = {**kept, **{r.run_id: r for r in new}}
    write_csv(campaign, records, out / "campaign.csv")
    write_junit(campaign, records, out / "junit.xml")
    plot(campaign, records, out / "campaign.png")
    counts = {k: sum(r.status == k for r in records.values()) for k in ("PASS", "FAIL", "ERROR")}
    print(f"ecu-stub: {counts['PASS']} passed, {counts['FAIL']} failed, {count(counts['ERROR'], 'error')} of "
          f"{count(len(campaign.runs), 'run')}; wrote {out / 'campaign.csv'}, {out / 'junit.xml'}, "
          f"{out / 'campaign.png'}")
    if interrupted:
        print(f"ecu-stub: interrupted: {len(records)} of {len(campaign.runs)} runs have results (kept); "
              "the same command again runs the rest", file=sys.stderr)
        return 130
    return 0 if counts["PASS"] == len(campaign.runs) else 1


def _at_least_one(text: str) -> int:
    """A count of workers: argparse names the option and exits 2 with this message."""
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of local Dask workers, at least 1, got '{text}'")
    return int(text)
