"""The bus: the frame contract (frames), what a node sees of it (view), simulated time from it
(sim_clock), lock-step's ticks and sent frames (lockstep), periodic and per-tick tasks (tasks),
SocketCAN's presence (socketcan) and the decoded recording (recording).

Every subpackage whose modules use python-can imports this package first (its __init__), so that
`can` is imported here, without its MF4 support."""

import sys


def _import_can_without_its_mf4_support() -> None:
    """python-can imports asammdf (and pandas) at `import can` when it is installed, for an MF4
    logger this package does not use (files/mdf_file writes run.mf4 with asammdf itself): 0.7 s on
    the development VM and 37 s in the qemu guest, in every process that touches the bus. Imported
    with asammdf hidden, python-can leaves its MF4 logger out; asammdf stays importable after."""
    if "can" in sys.modules or "asammdf" in sys.modules:
        return
    sys.modules["asammdf"] = None  # type: ignore[assignment]  # an import of it raises ImportError
    try:
        import can  # noqa: F401
    finally:
        del sys.modules["asammdf"]


_import_can_without_its_mf4_support()
