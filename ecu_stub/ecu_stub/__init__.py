"""Emulated ECU and the tools that read hilsim run folders.

Subpackages, each using only those before it: `common` (errors, YAML files, run folders),
`bus` (the frame codec and the bus machinery), `ecu` (the emulated ECU), `files`, `plots` and
`report` (measurement files, plots, the report page), `scenario`, `campaign`, and `cli` on top
(tests/test_layering.py checks the order)."""

__version__ = "0.1.0"
