"""Run the command line in-process as a user would, and check the contract on the result."""

from __future__ import annotations

import contextlib
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from jerkplan.cli.app import run

ALLOWED_EXIT_CODES = (0, 2, 3, 130)
"""Exit codes a run may end with on any input; 1 is a bug."""


@dataclass(frozen=True)
class Outcome:
    """A finished command: its exit code and what it printed."""

    code: int
    stdout: str
    stderr: str


def invoke(args: Sequence[str]) -> Outcome:
    """``jerkplan ARGS`` through the console entry point's `run`, output captured."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = run([str(a) for a in args])
    return Outcome(code, out.getvalue(), err.getvalue())


def snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every entry below ``folder`` and its bytes (None for folders and dangling links)."""
    return {
        str(path.relative_to(folder)): path.read_bytes() if path.is_file() else None
        for path in sorted(folder.rglob("*"))
    }


def assert_contract(outcome: Outcome, before: dict[str, bytes | None], folder: Path) -> None:
    """The contract on any input: an allowed code, no traceback, exit 2 is one line and
    leaves ``folder`` as it was; no other exit changes a file that was there before."""
    text = outcome.stdout + outcome.stderr
    assert outcome.code in ALLOWED_EXIT_CODES, text
    assert "Traceback" not in text, text
    after = snapshot(folder)
    if outcome.code == 2:
        assert len(outcome.stderr.strip().splitlines()) == 1, outcome.stderr
        assert after == before, "exit 2 changed files"
    for name, content in before.items():
        assert after.get(name) == content, f"{name} changed"
