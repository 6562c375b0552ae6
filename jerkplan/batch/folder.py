"""A sweep's output folder: checked, created, and written by one process at a time.

A sweep or a merge holds an OS-level lock (``fcntl.flock``) on `LOCK_FILE` in its folder
while it writes. The kernel drops the lock when the process ends, however it ends, so a
killed sweep never blocks its ``--resume``; a second sweep or merge into a held folder is
refused (exit 2) naming the holder's pid. The emptiness check runs under the lock, so two
sweeps started at once cannot both pass it.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import socket
from collections.abc import Iterator
from pathlib import Path

from jerkplan.errors import InputError

LOCK_FILE = ".jerkplan.lock"
"""The lock file in a folder being written; removed when the writer is done."""
_ATTEMPTS = 5


class FolderLock:
    """The lock on one folder, held through an open file descriptor."""

    def __init__(self, path: Path, fd: int) -> None:
        self.path = path
        self.fd = fd

    def move_into(self, folder: Path) -> None:
        """Move the (still held) lock file into ``folder``: a staging folder about to be
        renamed onto the locked one."""
        target = folder / LOCK_FILE
        os.rename(self.path, target)
        self.path = target

    def release(self) -> None:
        """Remove the lock file (if it is still this lock's) and drop the lock."""
        with contextlib.suppress(OSError):
            if os.stat(self.path).st_ino == os.fstat(self.fd).st_ino:
                os.unlink(self.path)
        os.close(self.fd)


def _holder(fd: int) -> str:
    with contextlib.suppress(OSError):
        text = os.pread(fd, 200, 0).decode("utf-8", "replace").split()
        if len(text) >= 2 and text[0].isdigit():
            return f"pid {text[0]} on {text[1]}"
    return "another process"


def lock_folder(folder: Path) -> FolderLock:
    """Take the lock of the existing folder ``folder``.

    Raises:
        InputError: another process holds it (named by its pid), or the folder cannot be
            written (read-only, permissions).
    """
    path = folder / LOCK_FILE
    for _ in range(_ATTEMPTS):
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW, 0o644)
        except OSError as exc:
            raise InputError(
                f"cannot write in the output folder: {exc.strerror or exc}", file=folder
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = _holder(fd)
            os.close(fd)
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise InputError(
                    f"cannot lock the output folder: {exc.strerror or exc}", file=folder
                ) from None
            raise InputError(
                f"another jerkplan sweep or merge ({holder}) is writing into this folder; "
                "wait for it to end, or give another -o",
                file=folder,
            ) from None
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if not same:  # its holder removed it as we opened it: take the new one
            os.close(fd)
            continue
        with contextlib.suppress(OSError):
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()} {socket.gethostname()}\n".encode(), 0)
        return FolderLock(path, fd)
    raise InputError("the output folder's lock keeps changing hands; try again", file=folder)


def _missing_parents(folder: Path) -> list[Path]:
    """``folder`` and each of its parents that does not exist yet, deepest first."""
    missing = []
    current = folder.absolute()
    while not current.exists() and not current.is_symlink() and current != current.parent:
        missing.append(current)
        current = current.parent
    return missing


def _check_kind(folder: Path) -> None:
    if folder.is_symlink() and not folder.exists():
        raise InputError(
            f"the output is a symbolic link to {os.readlink(folder)}, which does not exist",
            file=folder,
        )
    if folder.exists() and not folder.is_dir():
        raise InputError("the output exists and is not a folder", file=folder)


def is_empty(folder: Path) -> bool:
    """Whether ``folder`` holds nothing but a lock file."""
    return all(entry.name == LOCK_FILE for entry in folder.iterdir())


@contextlib.contextmanager
def claimed_folder(folder: Path, *, resume: bool) -> Iterator[FolderLock]:
    """Create ``folder`` if needed and hold its lock while the block runs.

    Without ``resume`` the folder must be empty (checked under the lock). When the block
    raises and the folder holds nothing but the lock, the folders this call created are
    removed again: a refused sweep writes nothing.

    Raises:
        InputError: the output is a file or a dangling link, cannot be created or written,
            is held by another process, or (without ``resume``) is not empty.
    """
    _check_kind(folder)
    created = _missing_parents(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        _remove(created)
        raise InputError(
            f"cannot create the output folder: {exc.strerror or exc}", file=folder
        ) from None
    try:
        lock = lock_folder(folder)
    except InputError:
        _remove(created)
        raise
    try:
        if not resume and not is_empty(folder):
            raise InputError(
                "the output folder exists and is not empty; give --resume to continue the "
                "sweep in it, or another -o",
                file=folder,
            )
        yield lock
    except BaseException:
        empty = lock.path.parent == folder and _only_lock(folder)
        lock.release()
        if empty:
            _remove(created)
        raise
    lock.release()


def _only_lock(folder: Path) -> bool:
    try:
        return is_empty(folder)
    except OSError:
        return False


def _remove(created: list[Path]) -> None:
    for path in created:  # deepest first
        with contextlib.suppress(OSError):
            path.rmdir()
