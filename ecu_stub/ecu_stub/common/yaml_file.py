"""YAML files read with their line numbers, so that every error names the
file, the line, the key and what was expected."""

from __future__ import annotations

import os
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError
from .suggest import did_you_mean


@dataclass
class Node:
    """A YAML mapping with the line of each key."""

    file: Path
    path: str
    values: dict[str, Any]
    lines: dict[str, int]
    line: int

    def where(self, key: str | None = None) -> str:
        line = self.lines.get(key, self.line) if key else self.line
        return f"{self.file}:{line}"

    def key_path(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str | None, what: str) -> ConfigError:
        return ConfigError(f"{self.where(key)}: '{self.key_path(key) if key else self.path}': {what}")

    def get(self, key: str, default: Any = ...) -> Any:
        if key not in self.values:
            if default is ...:
                raise self.fail(None, f"missing key '{key}'")
            return default
        return self.values[key]

    def number(self, key: str, default: Any = ..., lo: float = -1e300, hi: float = 1e300) -> float:
        v = self.get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
            raise self.fail(key, f"expected a number in [{lo:g}, {hi:g}], got {v!r}")
        return float(v)

    def numbers(self, key: str) -> list[float]:
        v = self.get(key)
        if not isinstance(v, list) or not v or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            raise self.fail(key, f"expected a non-empty list of numbers, got {v!r}")
        return [float(x) for x in v]

    def string(self, key: str, default: Any = ...) -> str:
        v = self.get(key, default)
        if not isinstance(v, str):
            raise self.fail(key, f"expected text, got {v!r}")
        return v

    def section(self, key: str) -> Node:
        v = self.get(key)
        if not isinstance(v, Node):
            raise self.fail(key, "expected a map of keys to values")
        return v

    def check_keys(self, known: Collection[str]) -> None:
        for k in self.values:
            if k not in known:
                raise self.fail(k, f"unknown key; expected one of: {', '.join(sorted(known))}"
                                + did_you_mean(k, sorted(known)))


def beside(file: Path, name: str) -> Path:
    """The path `name` that `file` gives relative to itself, normalised as it is printed
    (configs/scenarios/../engine_can.yaml is configs/engine_can.yaml)."""
    return Path(os.path.normpath(file.parent / name))


def _to_node(file: Path, path: str, node: yaml.Node) -> Any:
    if isinstance(node, yaml.MappingNode):
        values: dict[str, Any] = {}
        lines: dict[str, int] = {}
        for k, v in node.value:
            key = str(k.value)
            values[key] = _to_node(file, f"{path}.{key}" if path else key, v)
            lines[key] = k.start_mark.line + 1
        return Node(file, path, values, lines, node.start_mark.line + 1)
    if isinstance(node, yaml.SequenceNode):
        return [_to_node(file, f"{path}[{i}]", v) for i, v in enumerate(node.value)]
    return yaml.constructor.SafeConstructor().construct_object(node, deep=True)


def load(path: str | Path) -> Node:
    """Reads a YAML file whose top level is a mapping."""
    file = Path(path)
    try:
        root = yaml.compose(file.read_text(), Loader=yaml.SafeLoader)
    except OSError as e:
        raise ConfigError(f"{file}: cannot read the file: {e.strerror}") from e
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        raise ConfigError(f"{file}:{mark.line + 1 if mark else '?'}: YAML syntax error: {e}") from e
    if not isinstance(root, yaml.MappingNode):
        raise ConfigError(f"{file}: expected a map of keys to values at the top")
    result = _to_node(file, "", root)
    assert isinstance(result, Node)
    return result
