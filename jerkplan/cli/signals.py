"""SIGINT (Ctrl-C) and SIGTERM (CI runners, cluster schedulers): stop the search, keep the best.

Both signals are handled alike. A signal interrupts only the code run inside
`Interrupts.raising` (the search), and only the first signal does: it raises
`KeyboardInterrupt` there (or as the block is entered, if it came before), which the GA and
the polish turn into "the best so far". Every signal outside that block, and every later
one, is only recorded, so that writing the best so far runs to its end (atomically) however
many times the user presses Ctrl-C; the command then exits with 130 and says what it kept.

`handle_interrupts` blocks nest: an inner one shares the outer one's `Interrupts` and is
not armed until its own `raising` block. The console entry point holds the handlers for
the whole process and arms them for the command (so that SIGTERM stops any command, a
`validate` stuck on a slow disk included); a command that keeps something on a signal
opens its own block, inside which only its `raising` blocks are interrupted. A signal
after the command's work, while Python shuts down, is recorded instead of raised.

Usage (one run, or a loop of runs in a sweep)::

    with handle_interrupts() as interrupts:
        with interrupts.raising():
            solution = solve(problem)
        solution.write(path)               # never cut short by a signal
        if interrupts.interrupted:
            raise RunInterruptedError(f"stopped by {interrupts.first}; ...")
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Iterator
from types import FrameType
from typing import Any

HANDLED = (signal.SIGINT, signal.SIGTERM)
"""The signals that stop a run."""

_current: Interrupts | None = None
"""The `Interrupts` of the outermost `handle_interrupts` block, while one is open."""

_NOTE = b"\nstopping: finishing the write of the best result so far, then exiting\n"


class Interrupts:
    """The stop signals a command received, and whether one may interrupt right now."""

    def __init__(self) -> None:
        self.received: list[str] = []
        self._armed = False
        self._raised = False

    @property
    def interrupted(self) -> bool:
        """A stop signal has arrived."""
        return bool(self.received)

    @property
    def first(self) -> str | None:
        """The name of the first stop signal (``SIGINT`` or ``SIGTERM``), or None."""
        return self.received[0] if self.received else None

    @contextlib.contextmanager
    def raising(self) -> Iterator[None]:
        """While inside, the first stop signal raises `KeyboardInterrupt` (in the main thread).

        A first signal that arrived before the block raises as the block is entered; once
        one `KeyboardInterrupt` has been raised, no signal raises again.
        """
        if self.received and not self._raised:
            self._raised = True
            raise KeyboardInterrupt
        previous = self._armed
        self._armed = True
        try:
            yield
        finally:
            self._armed = previous

    def on_signal(self, number: int, frame: FrameType | None) -> None:
        """The handler installed for every signal in `HANDLED`."""
        del frame
        self.received.append(signal.Signals(number).name)
        if self._armed and not self._raised:
            self._raised = True
            raise KeyboardInterrupt
        if len(self.received) == 2:  # said once, with a plain write: safe in a handler
            with contextlib.suppress(OSError):
                os.write(2, _NOTE)


@contextlib.contextmanager
def handle_interrupts() -> Iterator[Interrupts]:
    """Handle SIGINT and SIGTERM with one `Interrupts` for the block; restore on exit.

    Outside the main thread (where Python allows no handlers) the signals keep their
    handlers and the returned `Interrupts` never records one.
    """
    global _current
    if _current is not None:
        outer_armed = _current._armed
        _current._armed = False  # this block decides where it may be interrupted
        try:
            yield _current
        finally:
            _current._armed = outer_armed
        return
    interrupts = Interrupts()
    if threading.current_thread() is not threading.main_thread():
        yield interrupts
        return
    previous: dict[signal.Signals, Any] = {}
    _current = interrupts
    try:
        for number in HANDLED:
            previous[number] = signal.signal(number, interrupts.on_signal)
        yield interrupts
    finally:
        _current = None
        for number, handler in previous.items():
            signal.signal(number, handler)


def ignore_from_now_on() -> None:
    """Ignore every stop signal (the process is about to exit; nothing is left to stop)."""
    if threading.current_thread() is threading.main_thread():
        for number in HANDLED:
            signal.signal(number, signal.SIG_IGN)
