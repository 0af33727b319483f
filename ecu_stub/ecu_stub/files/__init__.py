"""Measurement files of a run: the bus as BLF/ASC (bus_files), run.mf4 (mdf_file), LCM logs
(lcm_log)."""

from .. import bus  # noqa: F401  # python-can without its MF4 support, before bus_files imports it
