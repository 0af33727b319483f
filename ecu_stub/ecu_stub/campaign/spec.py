"""Test campaigns: a YAML file lists scenarios and the variations to run each
under (simulator settings, ECU calibration keys, fault lists); every
combination is one lock-step run. This module reads and checks the file and
expands it into runs, each with the hash of everything that decides its
result, so that a rerun can skip what already has one. Running them is
fan_out.py's, one run on a worker run.py's, the tables and the
plot results.py's."""

from __future__ import annotations

import hashlib
import itertools
import json
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..ecu.calibration import Calibration
from ..bus.frames import FrameCodec
from ..scenario.runner import Simulator
from ..scenario.schema import Scenario
from ..common.errors import ConfigError
from ..common.suggest import did_you_mean
from ..common.yaml_file import Node, beside, load

KEYS = {"name", "scenarios", "grid", "runs", "figure", "timeout_s", "cpus_per_run", "run_plots"}
# Which runs get their scenario.png: a plot costs about what a short run does (in the qemu guest
# more), and the runs an engineer opens are the ones that did not pass.
RUN_PLOTS = ("failed", "all", "none")
# The kinds of variation key: a simulator key (passed as --set), a key of the
# ECU calibration, or a list of faults (the simulator's can.faults).
SIM, ECU, FAULTS = "sim.", "ecu.", "faults"
# Outcomes every run has besides its scenario's assertions (scenario.judge).
RUN_OUTCOMES = ("simulator run", "ECU watchdog")


@dataclass(frozen=True)
class RunSpec:
    """One run, complete: a worker needs nothing else (all paths absolute)."""

    index: int                       # its place in the campaign (the table's order)
    run_id: str                      # folder name: the scenario and its inputs' hash, "tip_in_2500rpm-3fa9c2d1e0"
    scenario: str
    variation: dict[str, Any]        # campaign key -> value, as written in the campaign
    sim_settings: tuple[str, ...]    # KEY=VALUE for the simulator's --set
    calibration_yaml: str            # the ECU calibration with the variation's keys, as YAML ("" = the scenario's)
    partitions: tuple[tuple[str, ...], ...]  # the simulator config's worker groups (pinned per run on a worker)
    folder: str
    hilsim: str
    dbc: str
    emulated: bool
    timeout_s: float
    cpus_per_run: int
    run_plots: str = "failed"
    inputs_hash: str = ""


@dataclass(frozen=True)
class Campaign:
    file: Path
    name: str
    runs: list[RunSpec]
    keys: list[str]                  # the varied keys, in the order they appear
    figure: str                      # the outcome whose deciding value campaign.png plots
    assertions: list[str] = field(default_factory=list)  # every outcome name, in scenario order


def _leaves(d: Any, prefix: str = "") -> list[str]:
    """The dotted paths of a mapping's keys (every level: a whole section may be replaced too)."""
    if not isinstance(d, dict):
        return []
    return [p for k, v in d.items() for p in (f"{prefix}{k}", *_leaves(v, f"{prefix}{k}."))]


def _set_path(d: dict, path: str, value: Any) -> None:
    *parents, last = path.split(".")
    for p in parents:
        d = d[p]
    d[last] = value


PACKAGE = Path(__file__).resolve().parents[1]


def build_hash(hilsim: Path, package: Path = PACKAGE) -> str:
    """The build as a run sees it: the simulator binary and every module of this package, in
    every subpackage (named by its path in the package, so that a module moved is a change)."""
    h = hashlib.sha256()
    h.update(hilsim.read_bytes())
    for source in sorted(package.rglob("*.py")):
        h.update(source.relative_to(package).as_posix().encode() + source.read_bytes())
    return h.hexdigest()


def _files_of(config: Path, settings: tuple[str, ...]) -> list[Path]:
    """A simulator config and every file it or the settings name (parameters, bindings, FMUs, a
    state), relative to its folder or absolute, and the files those name in turn."""
    found: list[Path] = []

    def walk(v: Any, base: Path) -> None:
        if isinstance(v, dict):
            for x in v.values():
                walk(x, base)
        elif isinstance(v, list):
            for x in v:
                walk(x, base)
        elif isinstance(v, str) and (base / v).is_file() and (base / v).resolve() not in found:
            add((base / v).resolve())

    def add(f: Path) -> None:
        found.append(f)
        if f.suffix in (".yaml", ".yml"):
            walk(yaml.safe_load(f.read_text()), f.parent)

    add(config.resolve())
    for s in settings:
        walk(yaml.safe_load(s.partition("=")[2]), config.parent)
    return found


def inputs_hash(scenario: Scenario, dbc: Path, settings: tuple[str, ...], calibration_yaml: str, emulated: bool,
                build: str) -> str:
    """Everything that decides a lock-step run's result: the build, the scenario and the files it
    names, the simulator config with the files it and the settings name, the DBC, the variation as
    resolved. Not the bus name, the CPUs a worker picks or the output folder: a lock-step run gives
    the same result on any of them."""
    h = hashlib.sha256(b"hilsim-campaign-run-1\0" + build.encode())
    files = [scenario.file, *_files_of(scenario.simulator_config, settings), dbc]
    if scenario.initial_state:
        files.append(scenario.initial_state)
    if not calibration_yaml:
        files.append(scenario.calibration)
    for f in files:
        h.update(f.read_bytes() + b"\0")
    h.update(json.dumps([settings, calibration_yaml, emulated]).encode())
    return h.hexdigest()


def _worker_groups(config: Path, settings: tuple[str, ...]) -> tuple[tuple[str, ...], ...]:
    """The partitions of each of the config's workers (the last `executive.workers` setting wins)."""
    workers = (yaml.safe_load(config.read_text()).get("executive") or {}).get("workers")
    for s in settings:
        key, _, value = s.partition("=")
        if key == "executive.workers":
            workers = yaml.safe_load(value)
    if not isinstance(workers, list) or not workers:
        raise ConfigError(f"{config}: 'executive.workers': a campaign pins each run's workers to CPUs of its own "
                          "and needs the config's list of workers and their partitions")
    return tuple(tuple(w["partitions"]) for w in workers)


def pinned_workers(groups: tuple[tuple[str, ...], ...], cpus: list[int]) -> str:
    """The simulator's worker groups on the slot's CPUs; more groups than CPUs share them in turn."""
    merged: list[list[str]] = [[] for _ in range(min(len(groups), len(cpus)))]
    for i, g in enumerate(groups):
        merged[i % len(merged)] += g
    return "executive.workers=[" + ", ".join(f"{{cpu: {cpus[i]}, partitions: [{', '.join(p)}]}}"
                                             for i, p in enumerate(merged)) + "]"


Where = dict[str, tuple[Node, str]]  # a variation's keys -> the map and key they are written at


def _variations(n: Node) -> tuple[list[tuple[dict[str, Any], Where]], list[str]]:
    """The grid's combinations, then the listed runs, each with where its keys are written; the keys in order."""
    out: list[tuple[dict[str, Any], Where]] = []
    keys: list[str] = []
    if "grid" not in n.values and "runs" not in n.values:
        raise ConfigError(f"{n.where()}: expected 'grid:' (every combination of the values of its keys), "
                          "'runs:' (a list of variations) or both")
    if "grid" in n.values:
        grid = n.section("grid")
        for k, v in grid.values.items():
            if not isinstance(v, list) or not v:
                raise grid.fail(k, f"expected a non-empty list of values, got {v!r}")
            keys.append(k)
        where = {k: (grid, k) for k in keys}
        out += [(dict(zip(keys, combo)), where) for combo in itertools.product(*(grid.values[k] for k in keys))]
    if "runs" in n.values:
        items = n.get("runs")
        if not isinstance(items, list) or not items or not all(isinstance(r, Node) for r in items):
            raise n.fail("runs", "expected a list of variations (maps of key: value; {} runs the scenario as it is)")
        for r in items:
            keys += [k for k in r.values if k not in keys]
            out.append((dict(r.values), {k: (r, k) for k in r.values}))
    for values, where in out:
        for k in values:
            if not (k.startswith(SIM) or k.startswith(ECU) or k == FAULTS) or k in (SIM, ECU):
                node, key = where[k]
                raise node.fail(key, "expected sim.<simulator key> (passed as --set), ecu.<calibration key> or "
                                     "faults (a list of faults, as in a scenario)" + did_you_mean(k, ["faults"]))
    return out, keys


def _plain(v: Any) -> Any:
    """A value read with line numbers (yaml_file.Node) back to plain YAML data."""
    if isinstance(v, Node):
        return {k: _plain(x) for k, x in v.values.items()}
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def _flow(v: Any) -> str:
    """A value as --set takes it: YAML flow style on one line (JSON is)."""
    return v if isinstance(v, str) else json.dumps(v)


def load_campaign(path: Path, codec: FrameCodec, *, out: Path, hilsim: Path, dbc: Path,
                  emulated: bool) -> Campaign:
    """Reads and checks a campaign file: its keys, its scenarios, every variation against the ECU
    calibration and (through `hilsim run --check`) the simulator, before anything runs."""
    n = load(path)
    n.check_keys(KEYS)
    names = n.get("scenarios")
    if not isinstance(names, list) or not names or not all(isinstance(s, str) for s in names):
        raise n.fail("scenarios", "expected a list of scenario files (relative to this file)")
    scenarios = []
    for file in (beside(path, name) for name in names):
        if not file.is_file():
            raise n.fail("scenarios", f"no scenario file '{file}'")
        scenarios.append(Scenario.load(file, codec))
    variations, keys = _variations(n)
    timeout_s = n.number("timeout_s", 3600.0, lo=1, hi=1e6)
    cpus_per_run = n.get("cpus_per_run", 1)
    if isinstance(cpus_per_run, bool) or not isinstance(cpus_per_run, int) or not 1 <= cpus_per_run <= 1024:
        raise n.fail("cpus_per_run", f"expected a whole number of CPUs in [1, 1024], got {cpus_per_run!r}")
    run_plots = n.string("run_plots", "failed")
    if run_plots not in RUN_PLOTS:
        raise n.fail("run_plots", f"expected one of {', '.join(RUN_PLOTS)}, got '{run_plots}'"
                     + did_you_mean(run_plots, list(RUN_PLOTS)))
    build = build_hash(hilsim)
    runs: list[RunSpec] = []
    checked: set[tuple[Path, tuple[str, ...]]] = set()
    for scenario in scenarios:
        cal_keys = _leaves(yaml.safe_load(scenario.calibration.read_text()))
        for v, where in variations:
            v = {k: _plain(x) for k, x in v.items()}
            settings = tuple(f"{k[len(SIM):]}={_flow(x)}" for k, x in v.items() if k.startswith(SIM))
            if FAULTS in v:
                if not isinstance(v[FAULTS], list):
                    node, key = where[FAULTS]
                    raise node.fail(key, f"expected a list of faults, got {v[FAULTS]!r}")
                settings += (f"can.faults={json.dumps(v[FAULTS])}",)
            calibration = ""
            ecu = {k[len(ECU):]: x for k, x in v.items() if k.startswith(ECU)}
            if ecu:
                doc = yaml.safe_load(scenario.calibration.read_text())
                for k, x in ecu.items():
                    if k not in cal_keys:
                        node, key = where[ECU + k]
                        raise node.fail(key, f"no key '{k}' in the ECU calibration {scenario.calibration}"
                                             + did_you_mean(k, cal_keys))
                    _set_path(doc, k, x)
                calibration = yaml.safe_dump(doc, sort_keys=False)
                _check_calibration(calibration, ecu, where)
            groups = _worker_groups(scenario.simulator_config, settings)
            # The scenario's own settings (its faults, its state) are in the check too.
            if (scenario.file, settings) not in checked:
                _check_simulator(scenario, codec, hilsim, settings, groups, v, where)
                checked.add((scenario.file, settings))
            digest = inputs_hash(scenario, dbc, settings, calibration, emulated, build)
            # Named by its inputs: a rerun finds a result wherever the run now is in the campaign.
            run_id = f"{scenario.file.stem}-{digest[:10]}"
            runs.append(RunSpec(len(runs), run_id, str(scenario.file.resolve()), v, settings, calibration,
                                groups, str((out / run_id).resolve()),
                                str(hilsim.resolve()), str(dbc.resolve()), emulated, timeout_s, cpus_per_run, run_plots,
                                digest))
    if len({r.run_id for r in runs}) < len(runs):
        twice = next(r for r in runs if sum(x.run_id == r.run_id for x in runs) > 1)
        raise ConfigError(f"{path}: two runs of {Path(twice.scenario).name} have the same inputs "
                          f"({', '.join(f'{k}={x}' for k, x in twice.variation.items()) or 'as written'}): "
                          "a variation is listed twice")
    assertions = [*RUN_OUTCOMES, *dict.fromkeys(a.name for s in scenarios for a in s.assertions)]
    figure = n.string("figure", assertions[len(RUN_OUTCOMES)] if len(assertions) > len(RUN_OUTCOMES) else assertions[0])
    if figure not in assertions:
        raise n.fail("figure", f"no assertion '{figure}' in the campaign's scenarios" + did_you_mean(figure, assertions)
                     + f" (the assertions: {', '.join(assertions)})")
    return Campaign(path, n.string("name"), runs, keys, figure, assertions)


def _check_calibration(text: str, ecu: dict[str, Any], where: Where) -> None:
    with tempfile.NamedTemporaryFile("w", suffix=".yaml") as f:
        f.write(text)
        f.flush()
        try:
            Calibration.load(f.name)
        except ConfigError as e:
            # Its message names the calibration key: point at the campaign key that set it.
            reason = str(e).split(": ", 1)[-1]
            k = next((k for k in ecu if f"'{k}'" in reason), next(iter(ecu)))
            node, key = where[ECU + k]
            raise node.fail(key, f"the ECU calibration refuses {ECU}{k}={ecu[k]!r}: {reason}") from None


def _check_simulator(scenario: Scenario, codec: FrameCodec, hilsim: Path, settings: tuple[str, ...],
                     groups: tuple[tuple[str, ...], ...], variation: dict[str, Any], where: Where) -> None:
    """The simulator reads the run's config with the variation's settings and names what it refuses.
    Its workers are checked unpinned: a run pins them to its slot's CPUs (simulator_settings), so
    the CPUs written in the config need not exist here (the one-CPU guest has no CPU 1)."""
    unpinned = pinned_workers(groups, [-1] * len(groups))
    try:
        Simulator(hilsim, scenario, (*settings, unpinned)).check()
    except ConfigError as e:
        # Its message names the --set key; the campaign key it came from is where to point.
        text = str(e)
        key = next((k for k in variation if k != FAULTS and k.startswith(SIM) and f"'{k[len(SIM):]}'" in text),
                   FAULTS if FAULTS in variation and "can.faults" in text else None)
        if key is None:
            key = next((k for k in variation if k.startswith(SIM) or k == FAULTS), None)
        if key is None:
            raise
        node, k = where[key]
        raise node.fail(k, f"the simulator refuses this variation of {scenario.file.name}: {text}") from None


__all__ = ["Campaign", "RunSpec", "load_campaign", "build_hash", "pinned_workers", "KEYS"]
