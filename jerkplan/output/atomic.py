"""Atomic writes: a reader never sees a half-written file, and a failed run leaves none."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path


def _file_mode() -> int:
    """The mode an ordinary new file gets: 0o666 less the process's umask."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _temporary_beside(path: Path) -> Path:
    handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(handle)
    os.chmod(name, _file_mode())  # mkstemp makes 0o600; a result is an ordinary file
    return Path(name)


def write_files_atomically(contents: Sequence[tuple[Path, bytes]]) -> None:
    """Write every file to a temporary beside it, then rename them all into place.

    If any write fails, no target is touched and every temporary is removed.
    """
    staged: list[tuple[Path, Path]] = []
    try:
        for path, data in contents:
            path.parent.mkdir(parents=True, exist_ok=True)
            temporary = _temporary_beside(path)
            staged.append((temporary, path))
            with open(temporary, "wb") as stream:
                stream.write(data)
                stream.flush()
                os.fsync(stream.fileno())
        for temporary, path in staged:
            os.replace(temporary, path)
    finally:
        for temporary, _ in staged:
            with contextlib.suppress(FileNotFoundError):
                temporary.unlink()
