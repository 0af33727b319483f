"""`hilsim export-fmu`: the built-in models as FMI 2.0 and 3.0 model-exchange FMUs, checked by a third
party (FMPy validates and simulates them), and the seed paper's workflow: the engine's partitions
exported as FMUs and run partitioned by hilsim give the built-in partitioned engine's results.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import zipfile
from ctypes import POINTER, byref, c_double
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy", reason="fmpy is not installed: run tools/setup.sh")
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import (FMU2Model, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,  # noqa: E402
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CoSimulation, fmi2False)
from fmpy.fmi3 import FMU3Model, fmi3IntermediateUpdateCallback  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("HILSIM_BUILD_DIR", ROOT / "build"))
POINT = ROOT / "configs/engine_2500rpm.yaml"
ALLOWED_LIBRARIES = {"linux-vdso.so.1", "libstdc++.so.6", "libm.so.6", "libgcc_s.so.1", "libc.so.6"}


def export(hilsim: Path, out: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([hilsim, "export-fmu", *args, "-o", out], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def fmus(hilsim: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The exported FMUs, by name: engine (whole), cyl1 and airpath, FMI 2 and 3; one lag of two_lags."""
    out = tmp_path_factory.mktemp("exported")
    made = {}
    for version in (2, 3):
        for part in ("monolithic", "cyl1", "airpath"):
            name = f"{part}_fmi{version}"
            args = ["--config", str(POINT), "--fmi", str(version)] + ([] if part == "monolithic" else ["--partition", part])
            r = export(hilsim, out / f"{name}.fmu", *args)
            assert r.returncode == 0, r.stdout + r.stderr
            made[name] = out / f"{name}.fmu"
    r = export(hilsim, out / "lag1.fmu", "--model", "two_lags", "--parameters", str(ROOT / "configs/params/two_lags.yaml"),
               "--partition", "lag1")
    assert r.returncode == 0, r.stdout + r.stderr
    made["lag1"] = out / "lag1.fmu"
    return made


@pytest.mark.parametrize("name", ["monolithic_fmi2", "cyl1_fmi2", "airpath_fmi2", "monolithic_fmi3", "cyl1_fmi3",
                                  "airpath_fmi3", "lag1"])
def test_fmpy_finds_no_problem_in_the_exported_fmu(fmus: dict[str, Path], name: str) -> None:
    assert validate_fmu(str(fmus[name])) == []


@pytest.mark.parametrize("name", ["cyl1_fmi2", "monolithic_fmi3"])
def test_the_binary_needs_nothing_but_the_cpp_runtime_and_shows_only_fmi_functions(fmus: dict[str, Path], name: str,
                                                                                    tmp_path: Path) -> None:
    with zipfile.ZipFile(fmus[name]) as z:
        so = next(n for n in z.namelist() if n.endswith(".so"))
        z.extract(so, tmp_path)
    binary = tmp_path / so
    libraries = {line.split()[0] for line in subprocess.run(["ldd", binary], capture_output=True, text=True,
                                                            check=True).stdout.splitlines()}
    libraries = {lib for lib in libraries if not lib.startswith("/lib64/ld-linux")}
    assert libraries <= ALLOWED_LIBRARIES, libraries
    dynamic = subprocess.run(["readelf", "-d", binary], capture_output=True, text=True, check=True).stdout
    assert "RPATH" not in dynamic and "RUNPATH" not in dynamic, dynamic
    symbols = subprocess.run(["nm", "-D", "--defined-only", binary], capture_output=True, text=True, check=True).stdout
    names = [line.split()[-1] for line in symbols.splitlines() if line.split()[1] in "TtWw"]
    assert names and all(n.startswith(("fmi2", "fmi3")) for n in names), [n for n in names if not n.startswith("fmi")]


def test_the_model_description_carries_units_starts_and_the_state_structure(fmus: dict[str, Path]) -> None:
    md = fmpy.read_model_description(str(fmus["cyl1_fmi2"]))
    variables = {v.name: v for v in md.modelVariables}
    # Parameters from the parameter file, with their unit and source, tunable before initialisation.
    bore = variables["parameters.geometry.bore_m"]
    assert (bore.causality, bore.variability, float(bore.start), bore.unit) == ("parameter", "fixed", 0.0827, "m")
    # ... and the range their declaration gives (docs/parameters.md), so the importer can check a value too.
    assert (float(bore.min), float(bore.max)) == (0.01, 0.5)
    count = variables["parameters.valves.intake.count"]
    assert (float(count.min), float(count.max)) == (1, 4)
    # Inputs start at the run config's values, or at what feeds them in the whole engine at t = 0.
    assert float(variables["spark_adv"].start) == 25.0 and float(variables["fuel_mass"].start) == 1.54e-5
    assert 0.2e5 < float(variables["p_im"].start) < 1.2e5 and variables["p_im"].unit == "Pa"
    # The fault inputs start healthy: a tool that leaves them at their start fires every cylinder.
    assert float(variables["misfire"].start) == 0.0 and float(variables["injector_flow_fraction"].start) == 1.0
    assert md.numberOfContinuousStates == len(md.derivatives) > 0
    assert all(d.variable.derivative is not None and d.variable.derivative.causality == "local" for d in md.derivatives)
    assert md.numberOfEventIndicators > 0
    assert not md.modelExchange.providesDirectionalDerivative
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert "mdot_iv" in outputs and "tau_ind" in outputs


def test_an_exported_part_is_an_fmu_hilsim_runs_like_the_built_in_model(hilsim: Path, fmus: dict[str, Path],
                                                                        tmp_path: Path) -> None:
    """One lag of two_lags, exported and run back through hilsim's FMU import: the same numbers."""
    config = tmp_path / "lag.yaml"
    config.write_text(f"""
run: {{duration_s: 1.0, mode: afap}}
model:
  name: system
  components: [{{name: lag1, fmu: {fmus['lag1']}}}]
executive: {{communication_step_s: 0.001}}
solver: {{method: rk4, step_s: 0.0005}}
inputs: {{lag1.u: 1.0}}
logging: {{enabled: false}}
""")
    subprocess.run([hilsim, "run", config, "--out", tmp_path / "fmu"], check=True, capture_output=True, timeout=60)
    subprocess.run([hilsim, "run", ROOT / "configs/two_lags.yaml", "--out", tmp_path / "built_in", "--mode", "afap",
                    "--duration", "1", "--set", "solver.step_s=0.0005", "--set", "logging.enabled=false"],
                   check=True, capture_output=True, timeout=60)
    fmu = json.loads((tmp_path / "fmu/report.json").read_text())["partitions"][0]["final_outputs"]
    built_in = json.loads((tmp_path / "built_in/report.json").read_text())["partitions"][0]["final_outputs"]
    assert fmu["lag1.y"]["value"] == built_in["lag1.y"]["value"]
    assert fmu["lag1.y"]["unit"] == built_in["lag1.y"]["unit"] == "1"


def test_export_errors_name_what_is_wrong(hilsim: Path, tmp_path: Path) -> None:
    r = export(hilsim, tmp_path / "x.fmu", "--config", str(POINT), "--partition", "cyl9")
    assert r.returncode == 2 and "no partition 'cyl9'" in r.stderr and "cyl1" in r.stderr, r.stderr
    r = export(hilsim, tmp_path / "x.fmu", "--model", "engine")
    assert r.returncode == 2 and "--parameters" in r.stderr, r.stderr
    (tmp_path / "a_file").write_text("")
    r = export(hilsim, tmp_path / "a_file/x.fmu", "--config", str(POINT))
    assert r.returncode == 3 and f"cannot write the output folder '{tmp_path / 'a_file'}'" in r.stderr, r.stderr
    assert not (tmp_path / "x.fmu").exists()


# --- FMI semantics, through FMPy's low-level API -------------------------------------------------


def instance(path: Path, tmp: Path, name: str = "i") -> tuple[FMU2Model, dict[str, int]]:
    md = fmpy.read_model_description(str(path))
    unzipped = fmpy.extract(str(path), unzipdir=str(tmp / name))
    fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.modelExchange.modelIdentifier,
                    instanceName=name)
    fmu.instantiate(loggingOn=True)
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


def test_calls_in_the_wrong_state_or_on_unknown_variables_are_errors(fmus: dict[str, Path], tmp_path: Path) -> None:
    fmu, vr = instance(fmus["cyl1_fmi2"], tmp_path)
    with pytest.raises(Exception, match="status 3"):
        fmu.getReal([vr["p_im"]])               # not before initialisation
    with pytest.raises(Exception, match="status 3"):
        fmu.newDiscreteStates()                 # not outside event mode
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    with pytest.raises(Exception, match="status 3"):
        fmu.getReal([999999])                   # no such value reference
    with pytest.raises(Exception, match="status 3"):
        fmu.setReal([vr["parameters.geometry.bore_m"]], [0.09])  # a fixed parameter after initialisation
    with pytest.raises(Exception, match="status 3"):
        fmu.setReal([vr["mdot_iv"]], [1.0])     # an output
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("version", [2, 3])
def test_what_the_fmu_does_not_provide_is_an_error_logged_under_the_functions_name(fmus: dict[str, Path],
                                                                                  tmp_path: Path, version: int) -> None:
    """Both versions' entry points: a function the FMU does not provide returns Error and says which
    it was through the importer's logger; an instantiation of a kind it is not gives no instance."""
    path = fmus[f"cyl1_fmi{version}"]
    md = fmpy.read_model_description(str(path))
    unzipped = fmpy.extract(str(path), unzipdir=str(tmp_path / "fmu"))
    messages: list[tuple[int, str, str]] = []

    def keep(status: int, category: bytes, message: bytes) -> None:
        messages.append((status, category.decode(), message.decode()))

    kwargs = dict(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.modelExchange.modelIdentifier,
                  instanceName="i")
    if version == 2:
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, name, *m: keep(*m))
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        fmu = FMU2Model(**kwargs)
        fmu.instantiate(callbacks=callbacks)
        unsupported = {"fmi2GetFMUstate": fmu.getFMUstate,
                       "fmi2GetDirectionalDerivative": lambda: fmu.getDirectionalDerivative([0], [0], [1.0])}

        def co_simulation() -> int | None:  # a model-exchange binary of FMI 2 has no fmi2DoStep: the kind asked
            return fmu.fmi2Instantiate(b"s", fmi2CoSimulation, md.guid.encode(), b"", byref(callbacks), fmi2False,
                                       fmi2False)
    else:
        fmu = FMU3Model(**kwargs)
        fmu.instantiate(logMessage=lambda env, *m: keep(*m))
        unsupported = {"fmi3GetFMUState": fmu.getFMUState, "fmi3GetClock": lambda: fmu.getClock([0]),
                       "fmi3EnterStepMode": lambda: fmu.fmi3EnterStepMode(fmu.component)}

        def co_simulation() -> int | None:
            return fmu.fmi3InstantiateCoSimulation(b"s", md.guid.encode(), b"", False, False, False, False, None, 0,
                                                   None, fmu.logMessage, fmi3IntermediateUpdateCallback())
    for name, call in unsupported.items():
        messages.clear()
        with pytest.raises(FMICallException) as e:
            call()
        assert (e.value.function, e.value.status) == (name, 3)
        assert messages == [(3, "logStatusError", f"{name}: not provided by this FMU")]
    messages.clear()
    assert co_simulation() is None  # no instance
    instantiate = "fmi2Instantiate" if version == 2 else "fmi3InstantiateCoSimulation"
    assert [(s, c) for s, c, _ in messages] == [(3, "logStatusError")], messages
    assert messages[0][2].startswith(f"{instantiate}: this FMU is for model exchange only"), messages
    fmu.freeInstance()  # FMPy unloads the binary with it


def get_states(fmu: FMU2Model, n: int) -> np.ndarray:
    x = np.zeros(n)
    fmu.getContinuousStates(x.ctypes.data_as(POINTER(c_double)), n)
    return x


def test_instances_are_independent_and_reset_starts_over(fmus: dict[str, Path], tmp_path: Path) -> None:
    a, vr = instance(fmus["cyl1_fmi2"], tmp_path, "a")
    b, _ = instance(fmus["cyl1_fmi2"], tmp_path, "b")
    n = fmpy.read_model_description(str(fmus["cyl1_fmi2"])).numberOfContinuousStates
    for fmu, bore in ((a, 0.0827), (b, 0.09)):
        fmu.setReal([vr["parameters.geometry.bore_m"]], [bore])
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.newDiscreteStates()
        fmu.enterContinuousTimeMode()
    xa, xb = get_states(a, n), get_states(b, n)
    assert not np.array_equal(xa, xb)  # the bore sets the cylinder's initial mass
    moved = xa * 1.5
    a.setContinuousStates(moved.ctypes.data_as(POINTER(c_double)), n)
    assert np.array_equal(get_states(a, n), moved)
    a.reset()
    a.setupExperiment(startTime=0.0)
    a.enterInitializationMode()
    a.exitInitializationMode()
    assert np.array_equal(get_states(a, n), xa)  # back to the start values
    assert a.getReal([vr["parameters.geometry.bore_m"]]) == [0.0827]
    for fmu in (a, b):
        fmu.terminate()
        fmu.freeInstance()


# --- the engine, against hilsim's own runs -------------------------------------------------------


def read_csv(path: Path) -> dict[str, np.ndarray]:
    with path.open() as f:
        rows = list(csv.reader(f))
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {c.split(" [")[0]: data[:, i] for i, c in enumerate(rows[0])}


@pytest.mark.parametrize("coupling", ["relaxed", "strict"])
def test_the_engine_run_from_its_exported_partitions_is_the_built_in_engine(hilsim: Path, tmp_path: Path,
                                                                             coupling: str) -> None:
    """The seed paper's workflow: configs/engine_fmus.yaml (the build's exported FMUs, two workers)
    against configs/engine_2500rpm.yaml (the built-in partitioned engine): same code, same solver."""
    common = ["--duration", "0.2", "--set", f"executive.coupling={coupling}", "--set", "logging.enabled=false",
              "--set", "trace.every_n_steps=1"]
    for name, config in (("fmus", "configs/engine_fmus.yaml"), ("built_in", "configs/engine_2500rpm.yaml")):
        r = subprocess.run([hilsim, "run", ROOT / config, "--out", tmp_path / name, *common], capture_output=True,
                           text=True, timeout=300)
        assert r.returncode == 0, r.stdout + r.stderr
    fmus, built_in = read_csv(tmp_path / "fmus/outputs.csv"), read_csv(tmp_path / "built_in/outputs.csv")
    # The airpath FMU's outputs keep their components' names: airpath/airpath.crankshaft.omega.
    rename = {c: c.replace("airpath/airpath.", "airpath/", 1) for c in fmus}
    assert sorted(rename.values()) == sorted(built_in)
    worst = 0.0
    for c, values in fmus.items():
        want = built_in[rename[c]]
        scale = max(np.max(np.abs(want)), 1e-300)
        worst = max(worst, float(np.max(np.abs(values - want)) / scale))
    assert worst <= 1e-9, worst


def test_fmpy_runs_the_exported_engine_as_hilsim_runs_it(hilsim: Path, fmus: dict[str, Path], tmp_path: Path) -> None:
    """The whole engine (FMI 2) in FMPy (model exchange, CVode, rtol 1e-6) and in hilsim (monolithic,
    CVODE BDF, rtol = atol = 1e-6), 0.2 s at 2500 rpm part load. MAP and lambda within 1e-4 relative
    at every output row (two CVODE runs at rtol 1e-6 through ~150 valve, injection and combustion
    events; seen: 7e-6); the cycle-mean indicated torque, held between cycle ends: the same
    plateaus, each within 1e-3 relative (seen: 7e-5)."""
    r = subprocess.run([hilsim, "run", POINT, "--out", tmp_path / "hilsim", "--duration", "0.2", "--set",
                        "model.layout=monolithic", "--set", "executive.workers=[{partitions: [monolithic]}]",
                        "--set", "solver.method=cvode_bdf", "--set", "solver.rtol=1e-6", "--set", "solver.atol=1e-6",
                        "--set", "solver.step_s=0.001", "--set", "executive.communication_step_s=0.001",
                        "--set", "logging.enabled=false", "--set", "trace.every_n_steps=1"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    ours = read_csv(tmp_path / "hilsim/outputs.csv")
    signals = ["sensors.map", "sensors.lambda", "sensors.torque_ind_avg"]
    theirs = fmpy.simulate_fmu(str(fmus["monolithic_fmi2"]), fmi_type="ModelExchange", solver="CVode", stop_time=0.2,
                               output_interval=1e-3, relative_tolerance=1e-6, output=signals, timeout=120)
    assert theirs["time"][-1] == pytest.approx(0.2)
    t = ours["t"]
    for name in ["sensors.map", "sensors.lambda"]:
        mine = ours[f"monolithic/{name}"]
        np.testing.assert_allclose(np.interp(t, theirs["time"], theirs[name]), mine, rtol=1e-4, err_msg=name)

    def plateaus(v: np.ndarray) -> np.ndarray:
        return np.array([x for i, x in enumerate(v) if i == 0 or x != v[i - 1]])

    mine, fmpys = plateaus(ours["monolithic/sensors.torque_ind_avg"]), plateaus(theirs["sensors.torque_ind_avg"])
    assert len(mine) == len(fmpys) >= 4, (mine, fmpys)
    np.testing.assert_allclose(fmpys, mine, rtol=1e-3)


def test_fmpy_drives_one_cylinder_fmu_with_the_boundary_conditions_of_a_hilsim_run(
        hilsim: Path, tmp_path: Path) -> None:
    """cyl1's FMU alone in FMPy (model exchange, CVode), its inputs a structured array recorded from
    the built-in partitioned engine (0.2 s, RK4 at 50 us: the airpath's manifold states and the
    crankshaft speed each step); its pressure trace within 1 % of the peak pressure of hilsim's
    cylinder at every step (hilsim holds the inputs over each 50 us step, FMPy interpolates them;
    seen: 0.16 %)."""
    r = subprocess.run([hilsim, "run", POINT, "--out", tmp_path / "run", "--duration", "0.2", "--set",
                        "logging.enabled=false", "--set", "trace.every_n_steps=1"], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    run = read_csv(tmp_path / "run/outputs.csv")
    sources = {port: f"airpath/airpath.{port}" for port in ["p_im", "T_im", "p_em", "T_em", "F_em", "cam_in", "cam_ex"]}
    sources["omega"] = "airpath/crankshaft.omega"
    inputs = np.zeros(len(run["t"]), dtype=[("time", float)] + [(p, float) for p in [*sources, "spark_adv", "fuel_mass"]])
    inputs["time"] = run["t"]
    for port, column in sources.items():
        inputs[port] = run[column]
    inputs["spark_adv"], inputs["fuel_mass"] = 25.0, 1.54e-5  # engine_2500rpm.yaml's
    cylinder = fmpy.simulate_fmu(str(BUILD / "engine_fmus/cyl1.fmu"), fmi_type="ModelExchange", solver="CVode",
                                 stop_time=0.2, output_interval=5e-5, relative_tolerance=1e-7, input=inputs,
                                 output=["p"], timeout=120)
    ours = run["cyl1/cyl1.p"]
    peak = ours.max()
    assert peak > 1.5e6  # combustion happened
    deviation = np.abs(np.interp(run["t"], cylinder["time"], cylinder["p"]) - ours)
    assert deviation.max() <= 0.01 * peak, deviation.max() / peak


def test_fmi3_gives_what_fmi2_gives_and_logs_its_events_by_category(fmus: dict[str, Path]) -> None:
    """The same binary behind both versions: FMPy's FMI 3 run of the whole engine is FMI 2's, value for
    value; with debug logging on, each event comes through the logger callback under logEvents."""
    messages: list[tuple[int, str, str]] = []

    def logger(environment: object, status: int, category: bytes, message: bytes) -> None:
        messages.append((status, category.decode(), message.decode()))

    runs = {}
    for version in (2, 3):
        runs[version] = fmpy.simulate_fmu(str(fmus[f"monolithic_fmi{version}"]), fmi_type="ModelExchange",
                                          solver="CVode", stop_time=0.05, output_interval=1e-3, relative_tolerance=1e-6,
                                          output=["sensors.map", "sensors.lambda"], timeout=120,
                                          debug_logging=version == 3, logger=logger if version == 3 else None)
    for name in ["time", "sensors.map", "sensors.lambda"]:
        np.testing.assert_array_equal(runs[3][name], runs[2][name], err_msg=name)
    events = [m for _, category, m in messages if category == "logEvents"]
    assert events and all("crossed" in m for m in events), messages[:5]
