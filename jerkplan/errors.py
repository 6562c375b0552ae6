"""The one exception hierarchy of jerkplan; only the CLI turns it into a message and exit code."""

from __future__ import annotations

from enum import IntEnum
from pathlib import Path


class ExitCode(IntEnum):
    """The exit codes of every command; scripts and CI jobs branch on them."""

    OK = 0
    """done, and the result meets every limit"""
    BUG = 1
    """an internal error: a bug in jerkplan"""
    INPUT = 2
    """bad input (problem file, URDF, knots file, result file, command line); nothing written"""
    INFEASIBLE = 3
    """solved, but no trajectory met every limit; files written, marked infeasible"""
    INTERRUPTED = 130
    """interrupted (Ctrl-C, SIGTERM); the best so far written, marked interrupted"""


class JerkplanError(Exception):
    """Base class of every error jerkplan raises on purpose.

    Attributes:
        exit_code: the command's exit code when this error ends it.
        label: the word the console puts before the message.
    """

    exit_code: ExitCode = ExitCode.BUG
    label: str = "error"


class InputError(JerkplanError):
    """Bad input from a user: a problem file, URDF, knot file, CSV or command-line value.

    The message reads ``FILE:LINE: FIELD: MESSAGE`` with whatever parts are known, so that a
    person can go straight to the mistake.
    """

    exit_code = ExitCode.INPUT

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
    """No trajectory met every limit; raised after the least-violating one has been written.

    The message says which limits stay violated (or, when the kinematic bound proves the
    problem infeasible, which limit family makes it so).
    """

    exit_code = ExitCode.INFEASIBLE
    label = "infeasible"


class RunInterruptedError(JerkplanError):
    """The user or the scheduler stopped the run; raised after the best so far was written."""

    exit_code = ExitCode.INTERRUPTED
    label = "interrupted"


class SolverError(JerkplanError):
    """A solver ended with a status other than optimal or infeasible; its word is the message.

    Not a bug in jerkplan and not the user's input as such: exit code 3, like any run that
    ends without a trajectory that is known to meet every limit.
    """

    exit_code = ExitCode.INFEASIBLE
    label = "solver"
