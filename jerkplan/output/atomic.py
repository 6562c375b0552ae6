"""Atomic writes: a reader never sees a half-written file, and a failed run leaves none.

A target that is a symlink is written through: the file it points to is replaced and the
link stays. A write that fails (a full disk, a folder that cannot be written) is an
`InputError` naming the file, after every temporary has been removed.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

from jerkplan.errors import InputError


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


def _through_symlink(path: Path) -> Path:
    """The file ``path`` names: the target of a symlink (followed to the end), else itself."""
    return Path(os.path.realpath(path)) if os.path.islink(path) else path


def write_files_atomically(contents: Sequence[tuple[Path, bytes]]) -> None:
    """Write every file to a temporary beside it, then rename them all into place.

    If any write fails, no target is touched and every temporary is removed.

    Raises:
        InputError: a file could not be written (its folder, the disk, a permission).
    """
    staged: list[tuple[Path, Path]] = []
    current = Path()
    try:
        for given, data in contents:
            current = given
            path = _through_symlink(Path(given))
            path.parent.mkdir(parents=True, exist_ok=True)
            temporary = _temporary_beside(path)
            staged.append((temporary, path))
            with open(temporary, "wb") as stream:
                stream.write(data)
                stream.flush()
                os.fsync(stream.fileno())
        for temporary, path in staged:
            current = path
            os.replace(temporary, path)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise InputError(f"cannot write this file: {reason}", file=current) from None
    finally:
        for temporary, _ in staged:
            with contextlib.suppress(FileNotFoundError):
                temporary.unlink()
