"""The parts depend one way: every include and every link of a part is on its allowed list.

The core (models <- solvers <- executive, with the run-plugin interface) builds without YAML, CAN
or LCM; config reads YAML into core types and declares what a plugin's setup is; the CAN bridge,
the LCM logger and report (the trace and the end-of-run report) are run plugins over the core and
config, none using another; apps/hilsim, the composition root, may use everything. A part that includes
or links one it may not fails here, naming the file and line (or the CMakeLists line).
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# folder -> part, and the include prefix / CMake target of each part
PARTS = {
    "models": "models", "models/fmu": "fmu", "models/fmu_export": "fmu_export", "rt_core/solvers": "solvers", "rt_core/executive": "executive", "rt_core/host": "host",
    "rt_core/config": "config", "rt_core/logger": "logger", "rt_core/report": "report",
    "can_bridge": "can_bridge", "apps/hilsim": "app",
}
CORE = {"models", "solvers", "executive"}
ALLOWED = {
    "models": set(),
    "fmu": {"models"},
    "fmu_export": {"models"},
    "solvers": {"models"},
    "executive": {"models", "solvers"},
    "host": set(),
    "config": CORE | {"fmu"},
    "can_bridge": CORE | {"config"},
    "logger": CORE | {"config"},
    "report": CORE | {"config", "host"},
    "app": set(PARTS.values()) - {"app"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"(hilsim/(\w+)/|hilsim_lcm/)')
LINK = re.compile(r"target_link_libraries\((\w+)(.*?)\)", re.S)
TARGETS = {"hilsim_models": "models", "hilsim_fmu": "fmu", "hilsim_fmu_export": "fmu_export",
           "hilsim_fmu_runtime": "fmu_export", "hilsim_solvers": "solvers", "hilsim_executive": "executive",
           "hilsim_host": "host", "hilsim_config": "config", "hilsim_logger": "logger", "hilsim_report": "report",
           "hilsim_can_bridge": "can_bridge", "hilsim": "app", "hilsim_app_plugins": "app"}


def edges(root: Path) -> dict[tuple[str, str], str]:
    """(part, part it uses) -> where the first use is, from includes and CMake links."""
    found: dict[tuple[str, str], str] = {}
    for folder, part in PARTS.items():
        base = root / folder
        if not base.is_dir():
            continue
        for f in sorted(base.rglob("*")):
            # A file of a part nested in this one's folder (models/fmu in models) is that part's.
            if any(other != folder and other.startswith(folder + "/") and f.is_relative_to(root / other) for other in PARTS):
                continue
            if f.suffix in (".hpp", ".cpp", ".h"):
                for n, line in enumerate(f.read_text(errors="replace").splitlines(), 1):
                    m = INCLUDE.match(line)
                    if m:
                        used = "logger" if m.group(1) == "hilsim_lcm/" else m.group(2)
                        if used != part:
                            found.setdefault((part, used), f"{f.relative_to(root)}:{n}: {line.strip()}")
            elif f.name == "CMakeLists.txt":
                text = f.read_text()
                for m in LINK.finditer(text):
                    for lib in m.group(2).split():
                        used = TARGETS.get(lib)
                        if used and used != part:
                            line = text[:m.start()].count("\n") + 1
                            found.setdefault((part, used), f"{f.relative_to(root)}:{line}: links {lib}")
    return found


def violations(root: Path) -> list[str]:
    return [f"{where}: {part} may not use {used} (allowed: {', '.join(sorted(ALLOWED[part])) or 'nothing'})"
            for (part, used), where in sorted(edges(root).items())
            if used not in ALLOWED[part]]


def test_every_part_uses_only_what_it_may() -> None:
    assert violations(ROOT) == []


def test_the_plugins_do_not_know_each_other() -> None:
    """The CAN bridge, the LCM logger and the trace (report) are run plugins: none uses another."""
    plugins = {"can_bridge", "logger", "report"}
    assert [(p, u) for (p, u) in edges(ROOT) if p in plugins and u in plugins] == []


def test_a_planted_back_edge_fails(tmp_path: Path) -> None:
    (tmp_path / "models/src").mkdir(parents=True)
    (tmp_path / "models/src/planted.cpp").write_text('#include "hilsim/models/subsystem.hpp"\n'
                                                    '#include "hilsim/executive/executive.hpp"\n')
    (tmp_path / "rt_core/executive").mkdir(parents=True)
    (tmp_path / "rt_core/executive/CMakeLists.txt").write_text(
        "add_library(hilsim_executive x.cpp)\ntarget_link_libraries(hilsim_executive PUBLIC hilsim_solvers\n"
        "  hilsim_can_bridge PRIVATE hilsim_warnings)\n")
    assert violations(tmp_path) == [
        "rt_core/executive/CMakeLists.txt:2: links hilsim_can_bridge: executive may not use can_bridge "
        "(allowed: models, solvers)",
        'models/src/planted.cpp:2: #include "hilsim/executive/executive.hpp": models may not use executive '
        "(allowed: nothing)",
    ]


# The Python package ecu_stub: each subpackage may import only those below it (common and bus
# below ecu, below scenario, below campaign; files and plots on bus and common only; cli on top).
PY_PACKAGE = "ecu_stub/ecu_stub"
PY_ALLOWED = {
    "common": set(),
    "bus": {"common"},
    "ecu": {"common", "bus"},
    "files": {"common", "bus"},
    "plots": {"common", "bus"},
    "report": {"common", "plots"},
    "scenario": {"common", "bus", "ecu", "files", "plots", "report"},
    "campaign": {"common", "bus", "ecu", "scenario"},
    "cli": {"common", "bus", "ecu", "files", "plots", "report", "scenario", "campaign"},
}
PY_IMPORT = re.compile(r"^\s*(?:from\s+(\.+)(\w*)[\w.]*\s+import\s+(\w+)|from\s+ecu_stub\.(\w+)|import\s+ecu_stub\.(\w+))")


def python_edges(root: Path) -> dict[tuple[str, str], str]:
    """(subpackage, subpackage it imports) -> where the first such import is, lazy ones included."""
    found: dict[tuple[str, str], str] = {}
    base = root / PY_PACKAGE
    for f in sorted(base.rglob("*.py")):
        parts = f.relative_to(base).parts
        if len(parts) < 2:
            continue  # the package's own __init__: the version, no imports of its parts
        part = parts[0]
        for n, line in enumerate(f.read_text().splitlines(), 1):
            m = PY_IMPORT.match(line)
            if not m:
                continue
            dots, name, first, absolute, imported = m.groups()
            # `from ..x import` and `from .. import x` are the package's subpackage x; `from .y` stays in the part.
            used = absolute or imported or (part if dots == "." else name or first)
            if used != part and not used.startswith("__"):  # `from .. import __version__`: the package's own
                found.setdefault((part, used), f"{f.relative_to(root)}:{n}: {line.strip()}")
    return found


def python_violations(root: Path) -> list[str]:
    return [f"{where}: {part} may not import {used} (allowed: {', '.join(sorted(PY_ALLOWED.get(part, ()))) or 'nothing'})"
            for (part, used), where in sorted(python_edges(root).items())
            if used not in PY_ALLOWED.get(part, set())]


def test_every_python_subpackage_imports_only_what_it_may() -> None:
    assert set(p.name for p in (ROOT / PY_PACKAGE).iterdir() if (p / "__init__.py").is_file()) == set(PY_ALLOWED)
    assert python_violations(ROOT) == []


def test_a_planted_python_back_edge_fails(tmp_path: Path) -> None:
    (tmp_path / PY_PACKAGE / "bus").mkdir(parents=True)
    (tmp_path / PY_PACKAGE / "bus/planted.py").write_text("from ..common.errors import UsageError\n"
                                                          "from .frames import FrameCodec\n"
                                                          "from .. import common\n"
                                                          "def f():\n    from ..scenario.runner import Runner\n")
    (tmp_path / PY_PACKAGE / "files").mkdir()
    (tmp_path / PY_PACKAGE / "files/planted.py").write_text("import ecu_stub.plots.series\n")
    assert python_violations(tmp_path) == [
        "ecu_stub/ecu_stub/bus/planted.py:5: from ..scenario.runner import Runner: bus may not import scenario "
        "(allowed: common)",
        "ecu_stub/ecu_stub/files/planted.py:1: import ecu_stub.plots.series: files may not import plots "
        "(allowed: bus, common)",
    ]
