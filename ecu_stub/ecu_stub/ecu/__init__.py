"""The emulated ECU: shared types (types), its calibration file (calibration), the DTCs declared
once (dtcs), control laws (control), diagnostics (diagnostics) and the node on the bus (node)."""

from .. import bus  # noqa: F401  # python-can without its MF4 support, before node.py imports it
