"""Emulated ECU and the tools that read hilsim run folders."""

__version__ = "0.1.0"
