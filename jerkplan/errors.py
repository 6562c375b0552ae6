"""The one exception hierarchy of jerkplan; only the CLI turns it into a message and exit code."""

from __future__ import annotations

from pathlib import Path


class JerkplanError(Exception):
    """Base class of every error jerkplan raises on purpose."""

    exit_code: int = 1


class InputError(JerkplanError):
    """Bad input from a user: a problem file, URDF, knot file, CSV or command-line value.

    The message reads ``FILE:LINE: FIELD: MESSAGE`` with whatever parts are known, so that a
    person can go straight to the mistake.
    """

    exit_code = 2

    def __init__(
        self,
        message: str,
        *,
        file: str | Path | None = None,
        line: int | None = None,
        field: str | None = None,
    ) -> None:
        self.message = message
        self.file = str(file) if file is not None else None
        self.line = line
        self.field = field
        super().__init__(self.formatted())

    def formatted(self) -> str:
        """The one-line message shown to the user."""
        where = ""
        if self.file is not None:
            where = self.file if self.line is None else f"{self.file}:{self.line}"
        parts = [p for p in (where, self.field) if p]
        return ": ".join([*parts, self.message])


class InfeasibleProblemError(JerkplanError):
    """The problem has no trajectory that meets its limits (proved, not guessed)."""

    exit_code = 3
