"""`hilsim simulate` and FMU partitions against FMPy and against the built-in models.

Each of the project's test FMUs (tests/fmus, FMI 2.0 and 3.0) is simulated by hilsim (`hilsim
simulate`, CVODE BDF and RK4) and by FMPy (model exchange, CVode), and the two must agree at the
tolerances stated with each check, event-aware (rows next to an event are left out of
value-by-value comparisons, and the event times are compared instead). The two lags as FMUs,
partitioned on two workers, must give the built-in `two_lags` bit for bit under both couplings.
Every error of an FMU before the run is exit 2 with a message naming the FMU and what is wrong;
an Error status during the run is exit 1 with the outputs and report up to that step.
"""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy", reason="fmpy is not installed: run tools/setup.sh")

ROOT = Path(__file__).resolve().parents[2]
FMUS = Path(os.environ.get("HILSIM_BUILD_DIR", ROOT / "build")) / "tests" / "fmus"
VERSIONS = [2, 3]


def fmu(model: str, version: int) -> Path:
    path = FMUS / f"fmi{version}" / f"{model}.fmu"
    assert path.exists(), f"{path} is not built (target hilsim_test_fmus)"
    return path


def simulate(hilsim: Path, path: Path, out: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([hilsim, "simulate", path, "--out", out, *args], capture_output=True, text=True, timeout=120)


def table(path: Path) -> dict[str, np.ndarray]:
    """outputs.csv by column, named by the FMU's variable: "h" of simulate's "BB.h" and a run's "BB/BB.h [m]"."""
    with path.open() as f:
        rows = list(csv.reader(f))
    names = ["time" if c.startswith("t [") else c.split(" [")[0].split(".", 1)[1] for c in rows[0]]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {n: data[:, i] for i, n in enumerate(names)}


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("solver", ["cvode_bdf", "rk4"])
def test_lag_agrees_with_fmpy(hilsim: Path, tmp_path: Path, version: int, solver: str) -> None:
    path = fmu("Lag", version)
    r = simulate(hilsim, path, tmp_path, "--duration", "2", "--output-interval", "0.01", "--solver", solver,
                 "--rtol", "1e-8", "--set", "u=1", "--set", "tau=0.8")
    assert r.returncode == 0, r.stderr
    # The columns as the FMU names its variables, <instance>.<variable> (then the states, here x).
    assert (tmp_path / "outputs.csv").read_text().splitlines()[0] == "t [s],Lag.y [1],Lag.x [1]"
    ours = table(tmp_path / "outputs.csv")
    theirs = fmpy.simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode", stop_time=2.0,
                               output_interval=0.01, relative_tolerance=1e-8, start_values={"u": 1.0, "tau": 0.8})
    np.testing.assert_allclose(ours["time"], theirs["time"], rtol=0, atol=1e-12)
    # Both near the exact 1 - exp(-t/0.8): CVODE at rtol 1e-8, RK4 at a 1 ms step.
    np.testing.assert_allclose(ours["y"], theirs["y"], rtol=0, atol=1e-6)


def test_simulate_keeps_the_duration_and_says_when_it_shortens_the_step(hilsim: Path, tmp_path: Path) -> None:
    path = fmu("Lag", 2)
    r = simulate(hilsim, path, tmp_path / "a", "--duration", "1", "--output-interval", "0.3")
    assert r.returncode == 2, r.stdout + r.stderr
    assert "--output-interval 0.3: the 1 s to simulate (--duration) is not a whole number of output intervals" in r.stderr
    assert not (tmp_path / "a/outputs.csv").exists()  # not 0.9 s without a word
    r = simulate(hilsim, path, tmp_path / "b", "--duration", "1", "--output-interval", "0.01", "--step", "0.1",
                 "--solver", "rk4")
    assert r.returncode == 0, r.stdout + r.stderr
    assert ("hilsim simulate: --step 0.1 s is longer than the output interval: the solver steps at most 0.01 s"
            in r.stdout), r.stdout
    assert table(tmp_path / "b/outputs.csv")["time"][-1] == 1.0


@pytest.mark.parametrize("version", VERSIONS)
def test_bouncing_ball_agrees_with_fmpy_event_aware(hilsim: Path, tmp_path: Path, version: int) -> None:
    path = fmu("BouncingBall", version)
    r = simulate(hilsim, path, tmp_path, "--duration", "2", "--output-interval", "0.001", "--rtol", "1e-8")
    assert r.returncode == 0, r.stderr
    ours = table(tmp_path / "outputs.csv")
    theirs = fmpy.simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode", stop_time=2.0,
                               output_interval=0.001, relative_tolerance=1e-8)

    def rises(t: np.ndarray, v: np.ndarray) -> np.ndarray:  # the rows just after each bounce
        return t[1:][(v[1:] > 0) & (v[:-1] <= 0)]

    ours_b, theirs_b = rises(ours["time"], ours["v"]), rises(theirs["time"], theirs["v"])
    assert len(ours_b) == len(theirs_b) >= 4
    np.testing.assert_allclose(ours_b, theirs_b, rtol=0, atol=2e-3)  # within two output rows
    # Away from every bounce (more than 5 ms), the heights agree.
    t = ours["time"]
    away = np.min(np.abs(t[:, None] - theirs_b[None, :]), axis=1) > 5e-3
    theirs_h = np.interp(t, theirs["time"], theirs["h"])
    np.testing.assert_allclose(ours["h"][away], theirs_h[away], rtol=0, atol=1e-4)


@pytest.mark.parametrize("version", VERSIONS)
def test_staircase_steps_at_its_time_events(hilsim: Path, tmp_path: Path, version: int) -> None:
    r = simulate(hilsim, fmu("Staircase", version), tmp_path, "--duration", "5", "--output-interval", "0.05")
    assert r.returncode == 0, r.stderr
    ours = table(tmp_path / "outputs.csv")
    t = ours["time"]
    away = np.abs(t - np.round(t)) > 1e-6
    np.testing.assert_array_equal(ours["counter"][away], np.floor(t[away]))
    # On a step's own row the event has happened: outputs at t are after the event at t.
    on = ~away & (t > 0)
    np.testing.assert_array_equal(ours["counter"][on], np.round(t[on]))


@pytest.mark.parametrize("version", VERSIONS)
def test_feedthrough_of_every_input_type(hilsim: Path, tmp_path: Path, version: int) -> None:
    r = simulate(hilsim, fmu("Feedthrough", version), tmp_path, "--duration", "1", "--set", "u_real=1.5",
                 "--set", "u_int=3", "--set", "u_bool=true")
    assert r.returncode == 0, r.stderr
    ours = table(tmp_path / "outputs.csv")
    np.testing.assert_array_equal(ours["y"], np.full(len(ours["y"]), 2 * 1.5 + 3 + 1))
    np.testing.assert_allclose(ours["x"], 1.5 * ours["time"], rtol=0, atol=1e-9)


# A value of every type of the Types test FMU (tests/fmus/types.c), as --set and FMPy's start_values
# both take them; the integers at the ends of their ranges where a double holds them.
TYPE_VALUES = {"u_f64": "-2.25", "u_f32": "0.1", "u_i8": "-128", "u_u8": "255", "u_i16": "-32768",
               "u_u16": "65535", "u_i32": "-2147483648", "u_u32": "4294967295", "u_i64": "-9223372036854775808",
               "u_u64": "9223372036854775808", "u_bool": "false", "label": "a: b # c", "text": "hilsim",
               "blob": "00ff10", "bytes": "ff"}
FMI3_ONLY = {"u_f32", "u_i8", "u_u8", "u_i16", "u_u16", "u_u32", "u_i64", "u_u64", "blob", "bytes"}


@pytest.mark.parametrize("version", VERSIONS)
def test_every_variable_type_agrees_with_fmpy(hilsim: Path, tmp_path: Path, version: int) -> None:
    """Each number type and Boolean in and out through ports, String and Binary as start values: the
    same outputs as FMPy's from the same start values, the columns named as the FMU names them."""
    values = {k: v for k, v in TYPE_VALUES.items() if version == 3 or k not in FMI3_ONLY}
    path = fmu("Types", version)
    r = simulate(hilsim, path, tmp_path, "--duration", "0.1", "--output-interval", "0.01",
                 *[arg for name, value in values.items() for arg in ("--set", f"{name}={value}")])
    assert r.returncode == 0, r.stdout + r.stderr
    md = fmpy.read_model_description(str(path))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert (tmp_path / "outputs.csv").read_text().splitlines()[0].split(",") == ["t [s]"] + [f"Types.{o} [1]"
                                                                                          for o in outputs]
    ours = table(tmp_path / "outputs.csv")
    theirs = fmpy.simulate_fmu(str(path), fmi_type="ModelExchange", stop_time=0.1, output_interval=0.01,
                               start_values=values)
    for o in outputs:
        np.testing.assert_array_equal(ours[o], theirs[o].astype(float), err_msg=o)
    # What the FMU was given, exactly: each echo its input, the text's bytes counted and the bytes summed.
    expected = {"y_f64": -2.25, "y_i32": -2147483648, "y_bool": 0, "label_length": 8, "text_length": 6}
    if version == 3:
        expected |= {"y_f32": float(np.float32(0.1)), "y_i8": -128, "y_u8": 255, "y_i16": -32768, "y_u16": 65535,
                     "y_u32": 4294967295, "y_i64": -2.0**63, "y_u64": 2.0**63, "blob_sum": 0xff + 0x10,
                     "bytes_sum": 0xff}
    assert {o: ours[o][-1] for o in expected} == expected


def types_system(tmp: Path, version: int, parameters: str, rest: str = "") -> Path:
    """A run of the Types FMU as the component `types`, with `parameters` and `rest` (YAML) of its own."""
    config = tmp / "types.yaml"
    config.write_text(f"""run: {{duration_s: 0.01, mode: afap}}
model:
  name: system
  components:
    - name: types
      fmu: {fmu('Types', version)}
      parameters: {parameters}
{rest}
executive: {{communication_step_s: 0.001}}
solver: {{method: rk4, step_s: 0.001}}
logging: {{enabled: false}}
""")
    return config


def run(hilsim: Path, config: Path, out: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([hilsim, "run", config, "--out", out], capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("version", VERSIONS)
def test_unconnected_inputs_of_every_type_keep_their_start_values(hilsim: Path, tmp_path: Path, version: int) -> None:
    """No connection and no `inputs:`: each input, of any type, at the FMU's start value or the config's
    (parameters:, String and Binary too); a String or Binary input does not stop the FMU from running."""
    given = "{u_i32: -7, u_bool: false, label: 'x: y', text: ''" + (
        ", u_f32: 0.1, u_u64: 18446744073709549568, blob: 0a0B}" if version == 3 else "}")
    r = run(hilsim, types_system(tmp_path, version, given), tmp_path / "out")
    assert r.returncode == 0, r.stdout + r.stderr
    ours = table(tmp_path / "out/outputs.csv")
    expected = {"y_f64": 1.5, "y_i32": -7, "y_bool": 0, "label_length": 4, "text_length": 0}
    if version == 3:  # the FMU's starts but for u_f32, u_u64 (2^64 - 2048, a double) and blob
        expected |= {"y_f32": float(np.float32(0.1)), "y_u8": 200, "y_u32": 4e9, "y_i64": -5e9,
                     "y_u64": 18446744073709549568.0, "blob_sum": 0x0a + 0x0b, "bytes_sum": 1 + 2}
    assert {o: ours[o][-1] for o in expected} == expected


def test_a_string_input_cannot_be_connected_and_says_why(hilsim: Path, tmp_path: Path) -> None:
    config = types_system(tmp_path, 3, "{}", f"""    - {{name: lag, fmu: {fmu('Lag', 3)}}}
  connections:
    - [lag.y, types.text]""")
    r = run(hilsim, config, tmp_path / "out")
    assert r.returncode == 2, r.stdout + r.stderr
    assert f"{config}:10:" in r.stderr, r.stderr  # the connection's line
    assert ("component 'types' cannot connect its input 'text': it is of type String: hilsim's ports carry numbers "
            "and Booleans, so it takes a start value, no connection") in r.stderr, r.stderr


@pytest.mark.parametrize("version", VERSIONS)
def test_a_value_that_does_not_fit_its_type_is_refused_naming_it(hilsim: Path, tmp_path: Path, version: int) -> None:
    path, int32 = fmu("Types", version), "Integer" if version == 2 else "Int32"
    range_ = "expected an integer in [-2147483648, 2147483647]"
    # A start value from --set: before the run, naming the option, the variable, its type and the range.
    r = simulate(hilsim, path, tmp_path / "set", "--set", "u_i32=2147483648")
    assert r.returncode == 2, r.stdout + r.stderr
    assert f"--set u_i32=2147483648: {path}: 'u_i32' ({int32}) cannot be '2147483648': {range_}" in r.stderr, r.stderr
    # From a config's parameters: its file, line and key.
    config = types_system(tmp_path, version, "{label: x, u_i32: 2.5}")
    r = run(hilsim, config, tmp_path / "config")
    assert r.returncode == 2, r.stdout + r.stderr
    assert (f"{config}:7:" in r.stderr and "'model.components[0].parameters.u_i32': " in r.stderr
            and f"'u_i32' ({int32}) cannot be '2.5': {range_}" in r.stderr), r.stderr
    # An input's value in the run: the run fails at its first step, naming the instance, the variable,
    # the value and the range.
    r = run(hilsim, types_system(tmp_path, version, "{}", "inputs: {types.u_i32: 2.5}"), tmp_path / "run")
    assert r.returncode == 1, r.stdout + r.stderr
    assert f"FMU 'types' (Types): input 'u_i32' = 2.5 ({int32}) does not fit: {range_}, at t = 0 s" in r.stdout, r.stdout
    assert json.loads((tmp_path / "run/report.json").read_text())["end"] == "solver_failed"


def test_a_64_bit_integer_no_double_holds_is_refused_naming_it(hilsim: Path, tmp_path: Path) -> None:
    # An output: the run fails where the FMU gives it (2^53 + 1).
    r = run(hilsim, types_system(tmp_path, 3, "{offset: 9007199254740992, u_i64: 1}"), tmp_path / "output")
    assert r.returncode == 1, r.stdout + r.stderr
    assert ("FMU 'types' (Types): output 'y_i64' = 9007199254740993 (Int64) lies between two doubles, which "
            "hilsim's ports carry, at t = 0 s") in r.stdout, r.stdout
    # An input's start, which the port would have to carry: refused before the run.
    r = run(hilsim, types_system(tmp_path, 3, "{u_u64: 18446744073709551615}"), tmp_path / "input")
    assert r.returncode == 2, r.stdout + r.stderr
    assert ("input 'u_u64' starts at 18446744073709551615, which no double holds, as hilsim's ports carry doubles: "
            "give it a start value one holds") in r.stderr, r.stderr


def test_inspect_shows_every_type_and_which_are_ports(hilsim: Path) -> None:
    r = subprocess.run([hilsim, "inspect", fmu("Types", 3)], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    rows = {l.split()[0]: l.split()[1:] for l in r.stdout.splitlines() if l.startswith("  ") and l[2] != " "}
    assert rows["u_f32"] == ["input", "continuous", "Float32", "-", "0.1"], rows["u_f32"]
    assert rows["u_u64"] == ["input", "discrete", "UInt64", "-", "10000000000"], rows["u_u64"]
    assert rows["blob"] == ["parameter", "fixed", "Binary", "(no", "port)", "-", "c0ffee"], rows["blob"]
    assert rows["text"] == ["input", "discrete", "String", "(no", "port)", "-", "abc"], rows["text"]
    assert "hilsim cannot use" not in r.stdout, r.stdout


@pytest.mark.parametrize("version", VERSIONS)
def test_an_error_status_in_the_run_fails_it_with_what_came_before(hilsim: Path, tmp_path: Path, version: int) -> None:
    r = simulate(hilsim, fmu("ErrorAt", version), tmp_path, "--duration", "1", "--output-interval", "0.01")
    assert r.returncode == 1, r.stdout + r.stderr
    fn = "fmi2GetDerivatives" if version == 2 else "fmi3GetContinuousStateDerivatives"
    assert f"{fn} returned fmi{version}Error at t = 0.5" in r.stdout, r.stdout
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["end"] == "solver_failed"
    ours = table(tmp_path / "outputs.csv")
    assert 0.45 <= ours["time"][-1] < 0.5  # the rows before the failing step are there


def two_lags_system(tmp: Path, coupling: str, versions: tuple[int, int]) -> Path:
    config = tmp / f"fmu_lags_{coupling}.yaml"
    config.write_text(f"""
run: {{duration_s: 2.0, mode: afap}}
model:
  name: system
  components:
    - {{name: lag1, fmu: {fmu('Lag', versions[0])}, parameters: {{tau: 0.5, y0: 0}}}}
    - {{name: lag2, fmu: {fmu('Lag', versions[1])}, parameters: {{tau: 0.5, y0: 0}}}}
  connections:
    - [lag1.y, lag2.u]
executive:
  communication_step_s: 0.001
  coupling: {coupling}
  workers: [{{partitions: [lag1]}}, {{partitions: [lag2]}}]
solver: {{method: rk4, step_s: 0.0005}}
inputs: {{lag1.u: 1.0}}
logging: {{enabled: false}}
""")
    return config


@pytest.mark.parametrize("coupling", ["relaxed", "strict"])
@pytest.mark.parametrize("versions", [(2, 2), (3, 3), (2, 3)])
def test_two_lag_fmus_on_two_workers_are_the_built_in_two_lags(hilsim: Path, tmp_path: Path, coupling: str,
                                                               versions: tuple[int, int]) -> None:
    fmus, built_in = tmp_path / "fmus", tmp_path / "built_in"
    subprocess.run([hilsim, "run", two_lags_system(tmp_path, coupling, versions), "--out", fmus],
                   check=True, capture_output=True, text=True, timeout=60)
    subprocess.run([hilsim, "run", ROOT / "configs/two_lags.yaml", "--out", built_in, "--mode", "afap",
                    "--duration", "2", "--set", "executive.communication_step_s=0.001", "--set", "solver.method=rk4",
                    "--set", "solver.step_s=0.0005", "--set", "inputs.lag1.u=1.0", "--set", "logging.enabled=false",
                    "--set", f"executive.coupling={coupling}",
                    "--set", "executive.workers=[{partitions: [lag1]}, {partitions: [lag2]}]"],
                   check=True, capture_output=True, text=True, timeout=60)
    assert (fmus / "outputs.csv").read_bytes() == (built_in / "outputs.csv").read_bytes()


def broken(tmp: Path, name: str, edit: dict[str, bytes | None], version: int = 2) -> Path:
    """The Lag FMU (FMI 2 unless told) with entries replaced (bytes) or removed (None)."""
    out = tmp / f"{name}.fmu"
    with zipfile.ZipFile(fmu("Lag", version)) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.infolist():
            if item.filename in edit:
                if edit[item.filename] is not None:
                    dst.writestr(item.filename, edit[item.filename])
            else:
                dst.writestr(item, src.read(item.filename))
    return out


def description(version: int = 2) -> str:
    with zipfile.ZipFile(fmu("Lag", version)) as z:
        return z.read("modelDescription.xml").decode()


def binary_name() -> str:
    with zipfile.ZipFile(fmu("Lag", 2)) as z:
        return next(n for n in z.namelist() if n.endswith(".so"))


@pytest.mark.parametrize("case, expected", [
    ("missing", "no such FMU file"),
    ("not_a_zip", "not an FMU (an FMU is a zip archive)"),
    ("no_description", "has no modelDescription.xml"),
    ("malformed_xml", "modelDescription.xml is not well-formed XML"),
    ("co_simulation_only", "co-simulation only; hilsim runs model-exchange FMUs"),
    ("no_binary", "no binary for Linux x86_64"),
    ("missing_function", "lacks the function fmi2Instantiate"),
    ("unknown_variable", "has no variable 'taux' (did you mean 'tau'?)"),
])
def test_every_error_before_the_run_is_exit_2_naming_the_fmu(hilsim: Path, tmp_path: Path, case: str,
                                                             expected: str) -> None:
    xml = description()
    if case == "missing":
        path = tmp_path / "nothing.fmu"
    elif case == "not_a_zip":
        path = tmp_path / "text.fmu"
        path.write_text("not a zip")
    elif case == "no_description":
        path = broken(tmp_path, case, {"modelDescription.xml": None})
    elif case == "malformed_xml":
        path = broken(tmp_path, case, {"modelDescription.xml": xml[: len(xml) // 2].encode()})
    elif case == "co_simulation_only":
        path = broken(tmp_path, case, {"modelDescription.xml": xml.replace("<ModelExchange", "<CoSimulation").encode()})
    elif case == "no_binary":
        path = broken(tmp_path, case, {binary_name(): None})
    elif case == "missing_function":  # a real shared object that is no FMU
        libm = next(p for p in [Path("/lib/x86_64-linux-gnu/libm.so.6"), Path("/usr/lib/x86_64-linux-gnu/libm.so.6")] if p.exists())
        path = broken(tmp_path, case, {binary_name(): libm.read_bytes()})
    else:
        path = fmu("Lag", 2)
    args = ["--set", "taux=1"] if case == "unknown_variable" else []
    r = simulate(hilsim, path, tmp_path / "out", *args)
    assert r.returncode == 2, r.stdout + r.stderr
    assert expected in r.stderr, r.stderr
    assert str(path) in r.stderr or path.name in r.stderr, r.stderr


@pytest.mark.parametrize("version", VERSIONS)
def test_a_state_takes_a_start_value_within_the_fmus_limits(hilsim: Path, tmp_path: Path, version: int) -> None:
    # h is an output and a state with initial="exact" (as in the Reference FMUs' BouncingBall): dropped from
    # 2 m it first lands at sqrt(2 h / g), as FMPy has it.
    path = fmu("BouncingBall", version)
    r = simulate(hilsim, path, tmp_path / "h", "--duration", "1", "--output-interval", "0.001", "--rtol", "1e-8",
                 "--set", "h=2")
    assert r.returncode == 0, r.stdout + r.stderr
    ours = table(tmp_path / "h/outputs.csv")
    assert ours["h"][0] == 2.0
    theirs = fmpy.simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode", stop_time=1.0,
                               output_interval=0.001, relative_tolerance=1e-8, start_values={"h": 2.0})
    first_rise = ours["time"][int(np.argmax(ours["v"] > 0))]
    assert first_rise == pytest.approx(np.sqrt(2 * 2.0 / 9.81), abs=1.5e-3)
    assert first_rise == pytest.approx(theirs["time"][int(np.argmax(theirs["v"] > 0))], abs=1e-3)  # FMPy: event rows
    # Outside the declared limits (e: min 0, max 1): refused, the limits named, nothing run.
    r = simulate(hilsim, path, tmp_path / "e", "--set", "e=2")
    assert r.returncode == 2, r.stdout + r.stderr
    assert (f"hilsim: configuration error: --set e=2: {path}: 'e' = 2 is outside the FMU's limits: "
            'min="0", max="1" in modelDescription.xml') in r.stderr, r.stderr
    assert not (tmp_path / "e/outputs.csv").exists()
    # What the FMU calculates takes none, and the message says why.
    r = simulate(hilsim, path, tmp_path / "z", "--set", "z=1")
    assert r.returncode == 2, r.stdout + r.stderr
    assert "'z' is a continuous local that the FMU calculates (initial=\"calculated\")" in r.stderr, r.stderr


def with_variables(tmp: Path, name: str, variables: str) -> Path:
    """The FMI 3 Lag with `variables` (XML) added to its ModelVariables."""
    xml = description(3).replace("</ModelVariables>", variables + "\n  </ModelVariables>")
    return broken(tmp, name, {"modelDescription.xml": xml.encode()}, version=3)


def test_an_fmu_with_arrays_runs_where_they_are_not_needed(hilsim: Path, tmp_path: Path) -> None:
    path = with_variables(tmp_path, "arrays", """
    <Float64 name="A" valueReference="100" causality="parameter" variability="fixed" start="1 0 0">
      <Dimension start="3"/>
    </Float64>
    <String name="label" valueReference="101" causality="parameter" variability="fixed"><Start value="x"/></String>""")
    r = subprocess.run([hilsim, "inspect", path], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = {l.split()[0]: l for l in r.stdout.splitlines() if l.startswith("  ") and not l.startswith("    ")}
    assert rows["A"].split()[1:4] == ["parameter", "fixed", "Float64[3]"], rows["A"]
    assert re.search(r"String \(no port\) {2,}- ", rows["label"]), rows["label"]  # columns apart
    assert "hilsim cannot use 1 variable" in r.stdout, r.stdout  # the String is no port, but takes a start value
    assert "    A: an array [3]: arrays are not supported yet" in r.stdout, r.stdout
    # The run needs neither.
    r = simulate(hilsim, path, tmp_path / "run", "--duration", "1", "--set", "u=1")
    assert r.returncode == 0, r.stdout + r.stderr
    assert table(tmp_path / "run/outputs.csv")["y"][-1] == pytest.approx(1 - np.exp(-1 / 0.5), rel=1e-3)
    r = simulate(hilsim, path, tmp_path / "set", "--set", "A=1")
    assert r.returncode == 2, r.stdout + r.stderr
    assert "'A' is an array [3]: arrays are not supported yet, so it takes no start value from hilsim" in r.stderr


def test_an_fmi3_input_without_variability_is_continuous(hilsim: Path, tmp_path: Path) -> None:
    path = with_variables(tmp_path, "float32", """
    <Float32 name="w" valueReference="100" causality="input" start="0"/>""")
    r = subprocess.run([hilsim, "inspect", path], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stdout + r.stderr
    row = next(l for l in r.stdout.splitlines() if l.split()[:1] == ["w"])
    assert row.split()[1:3] == ["input", "continuous"], row


def test_simulate_errors_name_the_option_not_its_generated_file(hilsim: Path, tmp_path: Path) -> None:
    path = fmu("Lag", 2)
    cases = [(["--solver", "rk5"], "--solver rk5: 'solver.method': is 'rk5', expected one of"),
             (["--duration", "1e8"], "--duration 1e+08: 'run.duration_s': is 1e+08, expected a number in"),
             (["--set", "uu=1"], f"--set uu=1: {path}: 'Lag' has no variable 'uu' (did you mean 'u'?)")]
    for args, expected in cases:
        r = simulate(hilsim, path, tmp_path / "out", *args)
        assert r.returncode == 2, r.stdout + r.stderr
        assert r.stderr.startswith("hilsim: configuration error: " + expected), r.stderr
        assert "simulate.yaml" not in r.stderr, r.stderr
    long = broken(tmp_path, "long", {"modelDescription.xml": description().replace(
        'stopTime="5"', 'stopTime="1e8"').encode()})
    r = simulate(hilsim, long, tmp_path / "long")
    assert r.returncode == 2, r.stdout + r.stderr
    assert "the FMU's stopTime 1e+08 s (give --duration to simulate another time): 'run.duration_s'" in r.stderr
    # An output folder that is a file: the environment's, exit 3, said as `run` says it.
    (tmp_path / "a_file").write_text("")
    r = simulate(hilsim, path, tmp_path / "a_file")
    assert r.returncode == 3, r.stdout + r.stderr
    assert f"cannot write the output folder '{tmp_path / 'a_file'}': Not a directory" in r.stderr, r.stderr


def test_the_solver_table_keeps_a_long_partition_name_apart(hilsim: Path, tmp_path: Path) -> None:
    r = simulate(hilsim, fmu("BouncingBall", 2), tmp_path, "--duration", "0.1")
    assert r.returncode == 0, r.stdout + r.stderr
    assert any(l.split()[:2] == ["BouncingBall", "cvode_bdf"] for l in r.stdout.splitlines()), r.stdout


def test_inspect_lists_the_variables(hilsim: Path) -> None:
    r = subprocess.run([hilsim, "inspect", fmu("BouncingBall", 3)], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    assert "FMI 3.0" in r.stdout and "2 continuous states, 1 event indicators" in r.stdout
    line = next(l for l in r.stdout.splitlines() if l.split()[:1] == ["g"])
    assert line.split()[1:] == ["parameter", "fixed", "Float64", "m/s2", "9.81"]


def system_config(tmp: Path, components: str, connections: str) -> Path:
    config = tmp / "system.yaml"
    config.write_text(f"""run: {{duration_s: 0.1, mode: afap}}
model:
  name: system
  components:
{components}
  connections:
{connections}
executive: {{communication_step_s: 0.001}}
solver: {{method: rk4, step_s: 0.0005}}
inputs: {{lag1.u: 1.0}}
logging: {{enabled: false}}
""")
    return config


@pytest.mark.parametrize("connection, expected", [
    ("[lag1.yy, lag2.u]", "component 'lag1' has no output 'yy' (did you mean 'y'?); its outputs: y"),
    ("[lag1.u, lag2.u]", "'u' is an input: a connection runs from an output to an input"),
    ("[lagg1.y, lag2.u]", "'lagg1.y' names no component's port (component.port) (did you mean 'lag1'?)"),
    ("[lag1.y, ball.h0]", "component 'ball' has no input 'h0'"),
    ("[ball.h, lag2.u]", "'ball.h' is in m but 'lag2.u' is in 1: connect ports of one unit"),
])
def test_connection_mistakes_name_the_file_line_component_and_port(hilsim: Path, tmp_path: Path, connection: str,
                                                                   expected: str) -> None:
    config = system_config(tmp_path, f"""    - {{name: lag1, fmu: {fmu('Lag', 2)}}}
    - {{name: lag2, fmu: {fmu('Lag', 3)}}}
    - {{name: ball, fmu: {fmu('BouncingBall', 2)}}}""", f"    - {connection}")
    r = subprocess.run([hilsim, "run", config, "--out", tmp_path / "out"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stdout + r.stderr
    assert f"{config}:9:" in r.stderr, r.stderr  # the connection's line
    assert expected in r.stderr, r.stderr


def test_an_fmu_allowed_once_per_process_refuses_a_second_instance(hilsim: Path, tmp_path: Path) -> None:
    once = broken(tmp_path, "once", {"modelDescription.xml": description().replace(
        'canBeInstantiatedOnlyOncePerProcess="false"', 'canBeInstantiatedOnlyOncePerProcess="true"').encode()})
    config = system_config(tmp_path, f"""    - {{name: lag1, fmu: {once}}}
    - {{name: lag2, fmu: {once}}}""", "    - [lag1.y, lag2.u]")
    r = subprocess.run([hilsim, "run", config, "--out", tmp_path / "out"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "can be instantiated only once per process" in r.stderr and "'lag2'" in r.stderr, r.stderr


def test_a_failing_initialisation_is_exit_2_naming_the_function(hilsim: Path, tmp_path: Path) -> None:
    r = simulate(hilsim, fmu("Lag", 3), tmp_path, "--set", "tau=0")
    assert r.returncode == 2, r.stdout + r.stderr
    assert "fmi3ExitInitializationMode returned fmi3Error" in r.stderr, r.stderr


@pytest.mark.parametrize("version", VERSIONS)
def test_the_fmus_messages_and_allocations_reach_the_report(hilsim: Path, tmp_path: Path, version: int) -> None:
    r = simulate(hilsim, fmu("ErrorAt", version), tmp_path, "--duration", "1")
    assert r.returncode == 1, r.stdout + r.stderr
    messages = json.loads((tmp_path / "report.json").read_text())["partitions"][0]["messages"]
    assert any(m.startswith("ErrorAt: Error") and " at t = 0.5" in m and "error_time" in m for m in messages), messages
    assert "Messages of partition 'ErrorAt'" in r.stdout, r.stdout
    # FMI 2 FMUs allocate through the importer's callback, where it is counted.
    assert any("allocateMemory calls" in m for m in messages) == (version == 2), messages


@pytest.mark.parametrize("version", VERSIONS)
def test_the_fmus_messages_are_in_the_lcm_log_on_a_channel_of_their_own(hilsim: Path, tmp_path: Path,
                                                                        version: int) -> None:
    from ecu_stub.files.lcm_log import read_log, write_csvs

    simulate(hilsim, fmu("ErrorAt", version), tmp_path / "sim", "--duration", "1", "--set", "error_time=0.3")
    config = tmp_path / "sim/simulate.yaml"
    text = config.read_text()
    assert "enabled: false" in text
    config.write_text(text.replace("enabled: false", "enabled: true"))
    r = subprocess.run([hilsim, "run", config, "--out", tmp_path / "run"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1, r.stdout + r.stderr
    log = read_log(tmp_path / "run")
    messages = log.channels["HILSIM_MESSAGES"]
    # The test FMUs log their initial event iteration (logEvents), then ErrorAt its failure.
    assert [m.status for m in messages.messages] == ["OK", "Error"], messages
    assert messages.offered == 2 and messages.gaps == [], messages
    assert [m.seq for m in messages.messages] == [0, 1]
    m = messages.messages[1]
    assert (m.partition, m.part, m.category) == ("ErrorAt", "ErrorAt", "logStatusError"), m
    assert "error_time 0.29999999999999999" in m.text and 0.3 <= m.t_s < 0.3 + 1e-2, (m.t_s, m.text)
    assert messages.messages[0].t_s == 0.0
    assert "HILSIM_MESSAGES" in log.metadata.channels
    write_csvs(log, tmp_path / "csv")
    rows = list(csv.reader((tmp_path / "csv/HILSIM_MESSAGES.csv").open()))
    assert rows[0] == ["seq", "t_s", "partition", "part", "status", "category", "text"]
    assert rows[2][2:6] == ["ErrorAt", "ErrorAt", "Error", "logStatusError"] and rows[2][6] == m.text


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("solver", ["cvode_bdf", "rk4"])
def test_step_events_and_a_model_that_ends_the_run(hilsim: Path, tmp_path: Path, version: int, solver: str) -> None:
    """Stepper asks for one step event from 0.25 s (completedIntegratorStep) and ends the run at
    0.75 s (terminateSimulation): a clean end, exit 0, outputs up to then."""
    r = simulate(hilsim, fmu("Stepper", version), tmp_path, "--duration", "1", "--output-interval", "0.01",
                 "--solver", solver)
    assert r.returncode == 0, r.stdout + r.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["end"] == "terminated", report["end_reason"]
    assert "asked to end the run at t = 0.75 s" in report["end_reason"]
    ours = table(tmp_path / "outputs.csv")
    assert ours["time"][-1] == pytest.approx(0.75)
    t, steps = ours["time"], ours["steps"]
    assert np.all(steps[t < 0.25] == 0) and np.all(steps[t > 0.27] == 1)  # taken once, just after 0.25 s
