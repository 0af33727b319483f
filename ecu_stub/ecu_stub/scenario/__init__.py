"""Closed-loop scenarios: the file (schema), its assertions (assertions, one class per kind), a
run from its parts (runner), the recording (recording), the verdict (judge, outcome, result,
verdict) and the files a run leaves (files)."""

from .. import bus  # noqa: F401  # python-can without its MF4 support, before runner imports it
