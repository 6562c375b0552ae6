"""The rules an output path must meet, checked before any work is done.

- The trajectory path ends in ``.csv``; its ``result.json`` is the same path ending in
  ``.json``, so the two can never be the same file.
- Neither is an input of the run (the problem file, a knots file, the URDF), also not
  through a symlink or a hard link.
- Neither is a folder, a device, a pipe or a socket; an existing regular file is replaced.
- A symlink is written through: the file it points to is replaced, the link stays.
- A missing parent folder is created when the files are written; an existing ancestor
  must be a folder jerkplan may write into.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from jerkplan.errors import InputError

TRAJECTORY_SUFFIX = ".csv"
SUMMARY_SUFFIX = ".json"
_FIELD = "--output"


@dataclass(frozen=True)
class OutputPaths:
    """The two files a result is written to, as the user named them."""

    csv: Path
    json: Path


def summary_path(csv_path: Path) -> Path:
    """The JSON beside a CSV: same folder, same stem."""
    return Path(csv_path).with_suffix(SUMMARY_SUFFIX)


def _error(path: Path | str, message: str) -> InputError:
    return InputError(message, file=path, field=_FIELD)


def _same_file(target: Path, source: Path) -> bool:
    if os.path.realpath(target) == os.path.realpath(source):
        return True
    try:
        return os.path.samefile(target, source)
    except OSError:
        return False


def _check_existing(target: Path) -> None:
    try:
        info = os.stat(target)  # follows a symlink: the file written through it
    except (FileNotFoundError, NotADirectoryError):
        return  # not there yet (a parent that is a file: `_check_folder` says so)
    except OSError as exc:  # a symlink loop, a permission problem
        raise _error(target, f"cannot use this output: {exc.strerror or exc}") from None
    if stat.S_ISDIR(info.st_mode):
        raise _error(target, "is a folder; give a file path ending in .csv")
    if not stat.S_ISREG(info.st_mode):
        raise _error(target, "is a device, pipe or socket; jerkplan writes regular files only")


def _check_folder(target: Path) -> None:
    """The first existing ancestor of ``target`` must be a folder that can be written into."""
    folder = Path(os.path.realpath(target)).parent
    while not os.path.lexists(folder):
        folder = folder.parent
    if not folder.is_dir():
        raise _error(target, f"its folder {folder} is a file, not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise _error(target, f"cannot write into the folder {folder} (permission denied)")


def check_output_paths(
    csv_path: Path | str, inputs: Iterable[Path | str | None] = ()
) -> OutputPaths:
    """Check ``csv_path`` and the JSON beside it against the rules of this module.

    Args:
        csv_path: the trajectory CSV as given (``-o``).
        inputs: the files the run reads; None entries are skipped.

    Raises:
        InputError: a rule is broken; the message says which and what to give instead.
    """
    text = str(csv_path)
    if not text.strip():
        raise _error(text, "the output path is empty; give a file path ending in .csv")
    path = Path(text)
    if text.endswith(("/", os.sep)) or path.suffix.lower() != TRAJECTORY_SUFFIX or path.stem == "":
        raise _error(
            text,
            "the trajectory file must end in .csv (result.json is written beside it with the "
            "same name, ending in .json)",
        )
    paths = OutputPaths(csv=path, json=summary_path(path))
    sources = [Path(p) for p in inputs if p is not None]
    for target in (paths.csv, paths.json):
        _check_existing(target)
        for source in sources:
            if _same_file(target, source):
                raise _error(target, f"would overwrite the input file {source}; choose another")
        _check_folder(target)
    return paths
