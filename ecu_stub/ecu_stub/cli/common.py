"""What the commands share: the source tree's defaults, output folders made and checked before
any work, the run folder a command adds files to."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ..common.errors import OutputError, UsageError

# Defaults inside the source tree (the package is installed editable from it).
REPO = Path(__file__).resolve().parents[3]
DBC = REPO / "configs/engine.dbc"
HILSIM = REPO / "build/hilsim"
RUN_DIR_HELP = "a hilsim run folder or an ecu-stub scenario folder (its sim/)"


def output_dir(path: Path) -> Path:
    """Creates the folder `path` (and its parents) and checks that it can be written,
    before any work that would be lost."""
    if path.exists() and not path.is_dir():  # exit 3, as a file further up is (mkdir's ENOTDIR below)
        raise OutputError(f"cannot create the output folder {path}: a file is there")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"cannot create the output folder {path}: {e.strerror}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write in the output folder {path}: permission denied")
    return path


@contextmanager
def output_dir_left_only_if_used(path: Path) -> Iterator[Path]:
    """output_dir(path) for a command that may yet be refused (no SocketCAN, a bad campaign): the
    folders it made are removed again when the command fails before it wrote into them."""
    made = [p for p in (path, *path.parents) if not p.exists()]  # the deepest first
    output_dir(path)
    try:
        yield path
    except BaseException:
        for folder in made:
            try:
                folder.rmdir()
            except OSError:  # the command wrote there: what it left stays, and the folders above it
                break
        raise


def output_file(path: Path) -> Path:
    """Makes the folder of the file `path`, which must not be a folder itself."""
    if path.is_dir():
        raise UsageError(f"{path}: a folder (expected a file name, e.g. {path / 'plot.png'})")
    try:
        output_dir(path.parent)
    except OutputError as e:
        raise OutputError(f"cannot write {path}: {e}") from None
    return path


def run_folder_to_add_to(path: Path) -> None:
    """A run folder to add files to: checked to be one, and writable, before any work."""
    from ..common.run_folder import simulator_folder  # numpy: not for `--help`

    simulator_folder(path)
    output_dir(path)


def count(n: int, thing: str) -> str:
    """'1 run', '4 runs'."""
    return f"{n} {thing}{'' if n == 1 else 's'}"
