"""The package's failures, by what the user does about them: three kinds under one base, each
with the exit code hilsim gives the same kind (the CLI's EXIT_CODES maps them, docs/running.md
"Exit codes"). A failed verdict or a missing record is a command's own result, exit 1, not an
error. Every message is complete: the CLI prints it after "ecu-stub: "."""

from __future__ import annotations


class EcuStubError(Exception):
    """A failure this package reports in words."""


class UsageError(EcuStubError):
    """A bad argument, file or folder given to a command (exit 2, as hilsim's bad usage)."""


class ConfigError(UsageError):
    """A bad calibration, scenario, campaign or DBC file."""


class EnvironmentFailure(EcuStubError):
    """What the machine cannot do for the command: an output path it cannot write, no SocketCAN
    (exit 3, as hilsim's unwritable --out or missing CAN interface)."""


class OutputError(EnvironmentFailure):
    """An output path this process cannot write."""


class CanUnavailable(EnvironmentFailure):
    """No SocketCAN or no such interface; the message says what to do."""
