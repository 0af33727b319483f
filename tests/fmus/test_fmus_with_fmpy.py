"""The project's own test FMUs (tests/fmus, built by the `hilsim_test_fmus` target) against FMPy.

Every FMU, FMI 2.0 and FMI 3.0 alike, must pass `fmpy.validation.validate_fmu` (schema, model
structure, start values, units) and, simulated by FMPy as model exchange with its CVode and its
forward Euler solver, match the analytic answer at the tolerances stated with each check:

* Lag: y = 1 + (y0 - 1) exp(-t/tau) for a unit step u = 1 (tau, y0, u set as start values); under
  Euler exactly the discrete recurrence y[n] = 1 + (y0 - 1) (1 - h/tau)^n.
* BouncingBall: first impact at sqrt(2 h0 / g), rebound speed e sqrt(2 g h0), h0 the start of h (read event-aware, at
  the first rise of v), and at rest (h = v = 0, no more events) before the end.
* Staircase: counter == floor(t/period) and y == counter at every output point away from a step,
  and each step taken at its time event (the rows just before and after t = k period).
* Feedthrough: y == k u_real + u_int + u_bool at every output point (inputs as start values), and
  the state x = u_real t.
* ErrorAt: runs until error_time; past it FMPy raises on the Error status, after the FMU logged why
  through the logger, naming the derivatives function.
* Types: every output its input in the input's type (Float32 to the nearest float, each IntN and
  UIntN at the ends of its range), the String and Binary parameters and inputs measured (the text's
  bytes, the bytes' sum); a text longer than the model holds is refused with the reason logged.

Below the simulations, through FMPy's bindings of the FMI calls: two instances of one FMU in one
process (one loaded binary, two threads) share no state; an FMI 2 instance's memory all comes from
the importer's allocateMemory in fmi2Instantiate and goes back through freeMemory; calls the
standard forbids (a wrong token, setting a calculated variable or a parameter after initialization)
and a parameter the model cannot run with return Error with the reason logged; fmiReset restores
the start values.

The FMUs are looked for in $HILSIM_BUILD_DIR/tests/fmus/fmi{2,3}/<Model>.fmu (HILSIM_BUILD_DIR
defaults to build/ in the source tree); the tests skip when they are not built.
"""

from __future__ import annotations

import ctypes
import math
import os
import shutil
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fmpy
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[2]
FMUS = Path(os.environ.get("HILSIM_BUILD_DIR", ROOT / "build")) / "tests" / "fmus"
MODELS = ["Lag", "BouncingBall", "Staircase", "Feedthrough", "ErrorAt", "Stepper", "Manifold", "Types"]
VERSIONS = [2, 3]
SOLVERS = ["CVode", "Euler"]
G, E, H0 = 9.81, 0.7, 1.0  # BouncingBall: the starts of g, e (parameters) and h (a state)


def fmu_path(model: str, version: int) -> Path:
    path = FMUS / f"fmi{version}" / f"{model}.fmu"
    if not path.exists():
        pytest.skip(f"{path} is not built (the build's target hilsim_test_fmus makes it; "
                    f"HILSIM_BUILD_DIR picks the build folder)")
    return path


def simulate(model: str, version: int, solver: str, stop_time: float, **kwargs: Any) -> np.ndarray:
    """FMPy's model-exchange run to stop_time; one that stalls (an event never taken) fails after 30 s."""
    result = fmpy.simulate_fmu(str(fmu_path(model, version)), fmi_type="ModelExchange", solver=solver,
                               stop_time=stop_time, timeout=30, **kwargs)
    assert result["time"][-1] == pytest.approx(stop_time), f"FMPy stopped at t = {result['time'][-1]}"
    return result


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("model", MODELS)
def test_fmu_is_valid(model: str, version: int) -> None:
    assert validate_fmu(str(fmu_path(model, version))) == []


@pytest.mark.parametrize("version", VERSIONS)
def test_variables_as_declared(version: int) -> None:
    """The Lag's interface as the hilsim loader sees it: names, causalities, units, the state's nominal."""
    md = fmpy.read_model_description(str(fmu_path("Lag", version)))
    variables = {v.name: v for v in md.modelVariables}
    assert {n: variables[n].causality for n in ["tau", "y0", "u", "y", "x"]} == {
        "tau": "parameter", "y0": "parameter", "u": "input", "y": "output", "x": "local"}
    assert variables["tau"].unit == "s" and float(variables["tau"].start) == 0.5
    assert [d.variable.name for d in md.derivatives] == ["der(x)"]
    assert md.derivatives[0].variable.derivative is variables["x"]
    assert float(variables["x"].nominal) == 1.0
    assert md.numberOfContinuousStates == 1 and md.numberOfEventIndicators == 0


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("y0", [0.0, 0.25])
def test_lag_step_response(version: int, solver: str, y0: float) -> None:
    tau, h = 0.8, 1e-3  # FMPy's Euler takes one step per output interval
    r = simulate("Lag", version, solver, stop_time=2.0, output_interval=h, relative_tolerance=1e-8,
                 start_values={"tau": tau, "y0": y0, "u": 1.0})
    t, y = r["time"], r["y"]
    if solver == "CVode":
        np.testing.assert_allclose(y, 1 + (y0 - 1) * np.exp(-t / tau), rtol=0, atol=1e-6)
    else:  # the FMU's arithmetic, step by step: within rounding of the recurrence
        n = np.round(t / h)
        np.testing.assert_allclose(y, 1 + (y0 - 1) * (1 - h / tau) ** n, rtol=0, atol=1e-12)


@pytest.mark.parametrize("version", VERSIONS)
def test_manifold_fills_to_what_throttle_and_wastegate_let_through(version: int) -> None:
    inputs = {"throttle_cmd": 40.0, "wastegate_cmd": 50.0, "cam_in_cmd": 20.0, "cam_ex_cmd": 5.0}
    r = simulate("Manifold", version, "CVode", stop_time=0.5, output_interval=1e-3, relative_tolerance=1e-9,
                 start_values=inputs)
    p_amb, boost, tau = 101325.0, 80000.0 * 0.5, 0.05
    target = (p_amb + boost) * (0.25 + 0.75 * 0.40)
    want = target + (p_amb - target) * np.exp(-r["time"] / tau)
    np.testing.assert_allclose(r["map"], want, rtol=1e-6)
    np.testing.assert_allclose(r["boost_pressure"], p_amb + boost, rtol=1e-15)
    np.testing.assert_allclose(r["maf"], 3e-7 * want * (1 + 0.002 * 15.0), rtol=1e-6)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("version", VERSIONS)
def test_bouncing_ball(version: int, solver: str) -> None:
    # CVode locates the crossing (rtol 1e-8). Euler (one step per output interval) finds it at the
    # end of the step past it, up to 1.5 steps late (its height moves with the previous step's
    # speed), and bounces at the speed reached there.
    h = 1e-3
    r = simulate("BouncingBall", version, solver, stop_time=3.0, output_interval=h, relative_tolerance=1e-8)
    t, height, v = r["time"], r["h"], r["v"]
    first_rise = int(np.argmax(v > 0))  # the row just after the first event
    impact, rebound = math.sqrt(2 * H0 / G), E * math.sqrt(2 * G * H0)
    if solver == "CVode":
        assert t[first_rise] == pytest.approx(impact, abs=1e-6)
        assert v[first_rise] == pytest.approx(rebound, rel=1e-6)
    else:
        assert impact <= t[first_rise] <= impact + 1.5 * h
        assert v[first_rise] == pytest.approx(E * G * t[first_rise], rel=1e-9)
    assert height[first_rise] == 0.0  # reset to the ground
    assert np.all(height[first_rise:] >= -0.01)  # no falling through (Euler overshoots a step)
    # a rebound for each bounce faster than v_min = 0.1 m/s (10 of them; Euler gains a little energy
    # per flight, one more at most), then at rest (after about 2.5 s): exactly zero, no more events
    rebounds = sum(1 for k in range(100) if rebound * E**k >= 0.1)
    rises = np.count_nonzero((v[1:] > 0) & (v[:-1] <= 0))
    assert rises == rebounds == 10 if solver == "CVode" else rises in (rebounds, rebounds + 1)
    rest = t >= 2.7
    assert np.all(height[rest] == 0.0) and np.all(v[rest] == 0.0)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("period", [1.0, 0.7])
def test_staircase_time_events(version: int, solver: str, period: float) -> None:
    r = simulate("Staircase", version, solver, stop_time=5.5, output_interval=0.05, start_values={"period": period})
    t, counter, y = r["time"], r["counter"], r["y"]
    away = np.abs(t / period - np.round(t / period)) > 1e-6
    assert np.count_nonzero(away) > 50
    np.testing.assert_array_equal(counter[away], np.floor(t[away] / period))
    np.testing.assert_array_equal(y, counter)
    for k in range(1, int(5.5 / period) + 1):  # the step happens at its time, not a step later
        at = np.isclose(t, k * period, rtol=1e-9, atol=0)
        assert set(counter[at]) == {k - 1, k}, f"step {k} at t = {k * period}"


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("inputs", [
    {"u_real": 1.5, "u_int": 3, "u_bool": True},
    {"k": 3.0, "u_real": -0.25, "u_int": -2, "u_bool": False},
])
def test_feedthrough(version: int, solver: str, inputs: dict[str, Any]) -> None:
    r = simulate("Feedthrough", version, solver, stop_time=1.0, output_interval=0.01, relative_tolerance=1e-8,
                 start_values=inputs)
    k = inputs.get("k", 2.0)
    expected = k * inputs["u_real"] + inputs["u_int"] + (1.0 if inputs["u_bool"] else 0.0)
    np.testing.assert_array_equal(r["y"], np.full(len(r), expected))
    np.testing.assert_allclose(r["x"], inputs["u_real"] * r["time"], rtol=0, atol=1e-9)


@pytest.mark.parametrize("version", VERSIONS)
def test_types(version: int) -> None:
    numbers = {"u_f64": -2.25, "u_i32": -2**31, "u_bool": False}
    if version == 3:
        numbers |= {"u_f32": 0.1, "u_i8": -2**7, "u_u8": 2**8 - 1, "u_i16": -2**15, "u_u16": 2**16 - 1,
                    "u_u32": 2**32 - 1, "u_i64": -2**63, "u_u64": 2**64 - 1, "offset": 2**62}
    texts = {"label": "a: b", "text": "hilsim"} | ({"blob": "00ff10", "bytes": "ff"} if version == 3 else {})
    r = simulate("Types", version, "CVode", stop_time=0.1, output_interval=0.05, start_values=numbers | texts)
    fmi3_types = {"f32": np.float32, "i8": np.int8, "u8": np.uint8, "i16": np.int16, "u16": np.uint16,
                  "u32": np.uint32, "i64": np.int64, "u64": np.uint64}
    types = {"f64": np.float64, "i32": np.int32, "bool": np.bool_} | (fmi3_types if version == 3 else {})
    for suffix, dtype in types.items():
        want = numbers[f"u_{suffix}"] + (numbers["offset"] if suffix == "i64" else 0)
        assert r[f"y_{suffix}"].dtype == dtype and np.all(r[f"y_{suffix}"] == dtype(want)), suffix
    assert np.all(r["label_length"] == 4) and np.all(r["text_length"] == 6)
    if version == 3:
        assert np.all(r["blob_sum"] == 0xff + 0x10) and np.all(r["bytes_sum"] == 0xff)


class LogBook:
    """An FMPy logger (FMI 2: env, instance, status, category, message; FMI 3: env, status, category,
    message) that keeps (status, category, message)."""

    def __init__(self) -> None:
        self.messages: list[tuple[int, str, str]] = []

    def __call__(self, *args: Any) -> None:
        status, category, message = args[-3:]
        self.messages.append((int(status), category.decode(), message.decode()))


# FMPy's CVode swallows the exception of its right-hand side callback (a PytestUnraisableExceptionWarning)
# and raises on the next FMI call instead.
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("version", VERSIONS)
def test_error_at(version: int, solver: str) -> None:
    r = simulate("ErrorAt", version, solver, stop_time=0.45, output_interval=0.01)
    assert r["x"][-1] == pytest.approx(0.45, abs=1e-9)
    log = LogBook()
    with pytest.raises(FMICallException):
        simulate("ErrorAt", version, solver, stop_time=2.0, output_interval=0.01, logger=log)
    errors = [m for status, _, m in log.messages if status == 3]  # fmi2Error == fmi3Error == 3
    derivatives = "fmi2GetDerivatives" if version == 2 else "fmi3GetContinuousStateDerivatives"
    assert errors and errors[0].startswith(f"{derivatives}: ErrorAt: time "), errors
    # at the first evaluation from error_time on: Euler's step at 0.5, CVode's within its 0.04 s max step
    assert 0.5 <= float(errors[0].split()[3]) < 0.55


@pytest.mark.parametrize("version", VERSIONS)
def test_invalid_parameter_fails_initialization(version: int) -> None:
    log = LogBook()
    with pytest.raises(FMICallException):
        simulate("Lag", version, "Euler", stop_time=1.0, start_values={"tau": 0.0}, logger=log)
    assert log.messages[-1] == (3, "logStatusError", f"fmi{version}ExitInitializationMode: Lag: tau = 0 s, must be > 0")


@pytest.mark.parametrize("version", VERSIONS)
def test_a_text_longer_than_the_model_holds_is_refused(version: int) -> None:
    log = LogBook()
    with pytest.raises(FMICallException):
        simulate("Types", version, "Euler", stop_time=0.1, start_values={"label": "x" * 64}, logger=log)
    assert log.messages[-1] == (3, "logStatusError", f"fmi{version}SetString: 'label' takes at most 63 bytes, not 64")


def unpacked(model: str, version: int, folder: Path) -> Any:
    """The FMU unzipped into `folder` (one binary for all its instances); its model description."""
    shutil.unpack_archive(fmu_path(model, version), folder, format="zip")
    return fmpy.read_model_description(str(folder))


def enter_continuous_time(fmu: Any, md: Any, start_values: dict[int, float]) -> None:
    """Start values (Real/Float64 by value reference), initialization, the initial event update."""
    if md.fmiVersion == "2.0":
        fmu.setupExperiment(startTime=0.0)
        fmu.setReal(list(start_values), list(start_values.values()))
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.newDiscreteStates()
    else:
        fmu.setFloat64(list(start_values), list(start_values.values()))
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()


@pytest.mark.parametrize("version", VERSIONS)
def test_instances_are_independent(version: int, tmp_path: Path) -> None:
    """Two instances of one loaded binary, each with its own tau, stepped by forward Euler on two threads."""
    md = unpacked("Lag", version, tmp_path)
    fmi2 = md.fmiVersion == "2.0"
    vr = {v.name: v.valueReference for v in md.modelVariables}
    taus, h, steps = [0.5, 2.0], 1e-3, 1000
    instances = [fmpy.instantiate_fmu(str(tmp_path), md, "ModelExchange") for _ in taus]
    for fmu, tau in zip(instances, taus):
        enter_continuous_time(fmu, md, {vr["tau"]: tau, vr["u"]: 1.0})

    def run(fmu: Any) -> float:
        x = (ctypes.c_double * 1)()
        dx = (ctypes.c_double * 1)()
        for n in range(steps):
            fmu.setTime(n * h)
            (fmu.getDerivatives if fmi2 else fmu.getContinuousStateDerivatives)(dx, 1)
            x[0] += h * dx[0]
            fmu.setContinuousStates(x, 1)
        return (fmu.getReal if fmi2 else fmu.getFloat64)([vr["y"]])[0]

    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(run, instances))
    for y, tau in zip(results, taus):
        assert y == pytest.approx(1 - (1 - h / tau) ** steps, abs=1e-12)
    for fmu in instances:
        fmu.terminate()
        fmu.freeInstance()


def test_fmi2_memory_comes_from_the_callbacks(tmp_path: Path) -> None:
    """All of an FMI 2 instance's memory: allocateMemory in fmi2Instantiate, freeMemory in fmi2FreeInstance."""
    from fmpy import calloc, free
    from fmpy.fmi2 import (FMU2Model, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

    md = unpacked("BouncingBall", 2, tmp_path)
    allocated: list[int] = []
    freed: list[int] = []

    def allocate(n: int, size: int) -> int:
        allocated.append(calloc(n, size))
        return allocated[-1]

    def release(pointer: int | None) -> None:
        if pointer:
            freed.append(pointer)
            free(pointer)

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda *args: None)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(allocate)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(release)
    fmu = FMU2Model(guid=md.guid, unzipDirectory=str(tmp_path), modelIdentifier=md.modelExchange.modelIdentifier,
                    instanceName="ball")
    fmu.instantiate(callbacks=callbacks)
    at_instantiation = len(allocated)
    enter_continuous_time(fmu, md, {})
    fmu.setTime(0.5)
    fmu.enterEventMode()
    fmu.newDiscreteStates()
    fmu.terminate()
    assert at_instantiation > 0 and len(allocated) == at_instantiation
    fmu.freeInstance()
    assert sorted(freed) == sorted(allocated)


@pytest.mark.parametrize("version", VERSIONS)
def test_calls_the_standard_forbids_fail(version: int, tmp_path: Path) -> None:
    """Strict where the standard is: a wrong token, setting a calculated variable, a parameter after
    initialization each return Error with the reason logged; fmiReset restores the start values."""
    md = unpacked("Lag", version, tmp_path)
    fmi2 = md.fmiVersion == "2.0"
    vr = {v.name: v.valueReference for v in md.modelVariables}
    log = LogBook()
    token = md.guid
    md.guid = "{not this FMU}"
    with pytest.raises(Exception, match="instantiate"):
        fmpy.instantiate_fmu(str(tmp_path), md, "ModelExchange", logger=log)
    assert "not this FMU's" in log.messages[-1][2]
    md.guid = token
    fmu = fmpy.instantiate_fmu(str(tmp_path), md, "ModelExchange", logger=log)
    set_real, get_real = (fmu.setReal, fmu.getReal) if fmi2 else (fmu.setFloat64, fmu.getFloat64)
    with pytest.raises(FMICallException):
        set_real([vr["y"]], [1.0])
    assert log.messages[-1][2].endswith("'y' (value reference 4) cannot be set in Instantiated: the FMU calculates it")
    fmu.reset()
    enter_continuous_time(fmu, md, {vr["tau"]: 0.8})
    with pytest.raises(FMICallException):
        set_real([vr["tau"]], [0.9])
    assert "'tau' (value reference 1) cannot be set in Continuous-Time Mode" in log.messages[-1][2]
    fmu.reset()
    if fmi2:
        fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    assert get_real([vr["tau"]]) == [0.5]
    fmu.freeInstance()


@pytest.mark.parametrize("version", VERSIONS)
def test_stepper_asks_for_a_step_event_and_ends_the_run(version: int) -> None:
    r = fmpy.simulate_fmu(str(fmu_path("Stepper", version)), fmi_type="ModelExchange", solver="CVode",
                          stop_time=1.0, output_interval=0.01, timeout=30)
    assert r["time"][-1] == pytest.approx(0.75)  # terminateSimulation at end_at
    assert np.all(r["steps"][r["time"] < 0.25] == 0) and r["steps"][-1] == 1
