"""Reading a hilsim run folder: report.json and outputs.csv."""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import UsageError
from .suggest import nearest_of_many


class RunFolderError(UsageError):
    """A run folder that is missing a file or holds a malformed one."""


def split_column(name: str) -> tuple[str, str]:
    """("partition/port", "unit") of a column name "partition/port [unit]"."""
    label, _, unit = name.partition(" [")
    return label, unit.removesuffix("]")


@dataclass(frozen=True)
class Trace:
    """Partition outputs over time, one column per "partition/port [unit]"."""

    time_s: np.ndarray
    columns: list[str]
    values: np.ndarray  # shape (rows, columns)

    def index(self, name: str) -> int:
        """The column called `name`, with or without its unit ("lag2/lag2.y")."""
        for i, c in enumerate(self.columns):
            if c == name or split_column(c)[0] == name:
                return i
        raise KeyError(f"no column {name!r} in outputs.csv"
                       + nearest_of_many(name, [split_column(c)[0] for c in self.columns], "columns", "PARTITION/PORT"))

    def column(self, name: str) -> np.ndarray:
        return self.values[:, self.index(name)]

    def port(self, name: str) -> np.ndarray:
        """Values of a component port ("cyl1.p") whichever partition holds it,
        so the same code reads monolithic and partitioned runs."""
        for i, c in enumerate(self.columns):
            if split_column(c)[0].split("/", 1)[-1] == name:
                return self.values[:, i]
        raise KeyError(f"no port {name!r} in this run")


def simulator_folder(folder: Path, holding: str = "report.json") -> Path:
    """The hilsim run folder in `folder` that holds the file `holding`: itself, or a scenario folder's
    sim/. Every tool that reads a run takes either."""
    if not folder.is_dir():
        raise RunFolderError(f"{folder}: no such folder" if not folder.exists() else
                             f"{folder}: not a folder (expected a hilsim run folder or an ecu-stub scenario folder)")
    for candidate in (folder, folder / "sim"):
        if (candidate / holding).is_file():
            return candidate
    raise RunFolderError(f"{folder}: no {holding} here or in {folder / 'sim'} "
                         "(expected a hilsim run folder or an ecu-stub scenario folder)")


def write_whole(path: Path, write: Callable[[Path], object]) -> Path:
    """`path` whole or not at all, as hilsim writes its files: `write` fills a part file beside it
    (NAME.part.SUFFIX: asammdf gives what it saves the suffix .mf4), renamed over `path` once done."""
    part = path.with_name(f"{path.stem}.part{path.suffix}")
    try:
        write(part)
        os.replace(part, path)
    finally:
        part.unlink(missing_ok=True)
    return path


def load_report(folder: Path) -> dict:
    path = folder / "report.json"
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise RunFolderError(f"{path}: no report (is this a hilsim run folder?)") from None
    except json.JSONDecodeError as e:
        raise RunFolderError(f"{path}:{e.lineno}: not valid JSON: {e.msg}") from None


def load_trace(folder: Path) -> Trace:
    path = folder / "outputs.csv"
    try:
        with path.open(newline="") as f:
            rows = list(csv.reader(f))
    except FileNotFoundError:
        raise RunFolderError(f"{path}: no outputs trace") from None
    if not rows or rows[0][0] != "t [s]":
        raise RunFolderError(f"{path}:1: expected a header starting with 't [s]'")
    header = rows[0]
    data = []
    for line_no, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise RunFolderError(f"{path}:{line_no}: {len(row)} fields, expected {len(header)}")
        try:
            data.append([float(v) for v in row])
        except ValueError as e:
            raise RunFolderError(f"{path}:{line_no}: {e}") from None
    arr = np.array(data, dtype=float).reshape(len(data), len(header))
    return Trace(time_s=arr[:, 0], columns=header[1:], values=arr[:, 1:])
