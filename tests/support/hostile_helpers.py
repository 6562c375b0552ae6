"""Run the command line in-process as a user would, and check the contract on the result."""

from __future__ import annotations

import atexit
import contextlib
import io
import os
import time
from collections import Counter
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from pathlib import Path

from jerkplan.cli.app import run

ALLOWED_EXIT_CODES = (0, 2, 3, 130)
"""Exit codes a run may end with on any input; 1 is a bug."""
MAX_CPU_SECONDS = 5.0
"""CPU time one command may take on any input here (the inputs are small: ~0.1 s is usual)."""
REPORT_VARIABLE = "JERKPLAN_CORPUS_REPORT"
"""When set to a file path, the cases tried and handled cleanly per class are written there."""

TRIED: Counter[str] = Counter()
CLEAN: Counter[str] = Counter()


@dataclass(frozen=True)
class Outcome:
    """A finished command: its exit code and what it printed."""

    code: int
    stdout: str
    stderr: str
    seconds: float = 0.0


def invoke(args: Sequence[str | Path]) -> Outcome:
    """``jerkplan ARGS`` through the console entry point's `run`, output captured."""
    out, err = io.StringIO(), io.StringIO()
    started = time.process_time()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = run([str(a) for a in args])
    return Outcome(code, out.getvalue(), err.getvalue(), time.process_time() - started)


def snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every entry below ``folder`` and its bytes (None for folders and dangling links)."""
    return {
        str(path.relative_to(folder)): path.read_bytes() if path.is_file() else None
        for path in sorted(folder.rglob("*"))
    }


def contract_breaches(
    outcome: Outcome,
    before: dict[str, bytes | None],
    folder: Path,
    may_change: Collection[str] = (),
) -> list[str]:
    """What ``outcome`` breaks of the contract on any input (empty: handled cleanly).

    An allowed exit code; no traceback; bounded CPU time; exit 2 prints one line and leaves
    ``folder`` as it was; no exit changes a file that was there before, except the outputs
    named in ``may_change`` (paths relative to ``folder``).
    """
    text = outcome.stdout + outcome.stderr
    breaches = []
    if outcome.code not in ALLOWED_EXIT_CODES:
        breaches.append(f"exit {outcome.code}")
    if "Traceback" in text:
        breaches.append("a traceback")
    if outcome.seconds > MAX_CPU_SECONDS:
        breaches.append(f"{outcome.seconds:.1f} s of CPU")
    after = snapshot(folder)
    if outcome.code == 2:
        if len(outcome.stderr.strip().splitlines()) != 1:
            breaches.append("exit 2 without exactly one line on stderr")
        if after != before:
            breaches.append("exit 2 changed files")
    for name, content in before.items():
        if name not in may_change and after.get(name) != content:
            breaches.append(f"{name} changed")
    return breaches


def assert_contract(
    outcome: Outcome,
    before: dict[str, bytes | None],
    folder: Path,
    *,
    kind: str = "other",
    may_change: Collection[str] = (),
) -> None:
    """Assert `contract_breaches` is empty, counting the case under ``kind``."""
    breaches = contract_breaches(outcome, before, folder, may_change)
    TRIED[kind] += 1
    CLEAN[kind] += not breaches
    assert not breaches, (breaches, outcome)


def _write_report() -> None:
    target = os.environ.get(REPORT_VARIABLE)
    if not target or not TRIED:
        return
    lines = [f"{kind}\t{TRIED[kind]}\t{CLEAN[kind]}" for kind in sorted(TRIED)]
    TRIED.clear()
    CLEAN.clear()  # written once: a second call (atexit after an explicit one) adds nothing
    with contextlib.suppress(OSError), open(target, "a", encoding="utf-8") as stream:
        stream.write("\n".join(lines) + "\n")


atexit.register(_write_report)
