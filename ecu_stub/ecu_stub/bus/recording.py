"""The decoded bus as a table: a row per bench tick (simulated time), a column per signal."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Recording:
    """Rows of the decoded bus at each bench tick (simulated time), plus the ECU's internals."""

    columns: list[str] = field(default_factory=list)
    rows: list[list[float]] = field(default_factory=list)

    def column(self, name: str) -> list[float]:
        i = self.columns.index(name)
        return [r[i] for r in self.rows]

    def write_csv(self, path: Path, units: dict[str, str]) -> None:
        with path.open("w") as f:
            f.write(",".join(f"{c} [{units.get(c, '')}]" for c in self.columns) + "\n")
            for r in self.rows:
                f.write(",".join(f"{x:.9g}" for x in r) + "\n")
