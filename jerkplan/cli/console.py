"""The terminal side: consoles, and turning jerkplan's errors into a message and exit code."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, Protocol, TypeVar

import typer
from rich.console import Console, ConsoleDimensions
from rich.text import Text

try:  # typer from 0.2x carries its own copy of click
    from typer._click.exceptions import ClickException, NoArgsIsHelpError, UsageError
except ImportError:  # pragma: no cover - older typer, on click itself
    from click.exceptions import ClickException, NoArgsIsHelpError, UsageError  # type: ignore[assignment]

__all__ = ["ClickException", "NoArgsIsHelpError", "UsageError", "guarded", "print_error"]

from jerkplan.errors import ExitCode, JerkplanError

PIPE_WIDTH = 10_000
"""Columns of a console that is not a terminal (a pipe, a file, a CI log): tables keep their
natural width instead of being cut to 80 columns. ``COLUMNS`` in the environment wins."""


class _Console(Console):
    """A console as wide as its terminal, and as wide as its content when not a terminal."""

    def __init__(self, *args: Any, width: int | None = None, **kwargs: Any) -> None:
        super().__init__(*args, width=width, **kwargs)
        self._width = width  # not COLUMNS at import time: `size` reads it when it prints

    @property
    def size(self) -> ConsoleDimensions:
        dimensions = super().size
        if self.is_terminal or self._environ.get("COLUMNS") or self._width is not None:
            return dimensions
        return ConsoleDimensions(PIPE_WIDTH, dimensions.height)

    @size.setter
    def size(self, new_size: tuple[int, int]) -> None:
        width, height = new_size
        self._width, self._height = width, height


stdout = _Console(highlight=False, soft_wrap=True)
"""Plain lines (``wrote PATH``) are never wrapped, so scripts read a path in one line; tables
and panels still fit the width."""


class _Generation(Protocol):
    """Statistics of one GA generation, numbered from 1."""

    @property
    def generation(self) -> int: ...


Stats = TypeVar("Stats", bound=_Generation)
stderr = _Console(stderr=True, highlight=False, soft_wrap=True)


def _printable(text: str) -> str:
    """``text`` with every control or other unprintable character written as an escape
    (``\\x1b``): one line on any terminal, and no escape sequence from user text."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode() for c in text)


MAX_MESSAGE = 2000
"""Longest error line printed, in characters (a value quoted from a hostile file is cut)."""


def print_error(label: str, message: str) -> None:
    """``label: message`` on stderr in one line; the message is never read as markup."""
    text = _printable(message)
    if len(text) > MAX_MESSAGE:
        text = f"{text[: MAX_MESSAGE - 20]} ... ({len(text)} characters)"
    stderr.print(Text.assemble((f"{label}:", "bold red"), " ", text))


@contextmanager
def user_errors() -> Iterator[None]:
    """Show a `JerkplanError` as one line on stderr and exit with its code; no traceback.

    A stop signal before there is anything to keep exits with 130; a `MemoryError` (a size
    the memory budget let through) is exit 2 with what to lower; any other exception is a
    bug in jerkplan: one line and exit 1 (``JERKPLAN_DEBUG=1`` shows the traceback).
    """
    try:
        yield
    except JerkplanError as exc:
        print_error(exc.label, str(exc))
        raise typer.Exit(int(exc.exit_code)) from None
    except KeyboardInterrupt:  # a stop signal before there was anything to keep
        print_error("interrupted", "stopped before a result was computed; nothing written")
        raise typer.Exit(int(ExitCode.INTERRUPTED)) from None
    except (typer.Exit, typer.Abort, ClickException):
        raise
    except MemoryError:
        print_error(
            "error",
            "out of memory: lower ga.population, task.knots or sampling.per_segment, "
            "or the memory budget (--max-memory, JERKPLAN_MAX_MEMORY); nothing written",
        )
        raise typer.Exit(int(ExitCode.INPUT)) from None
    except Exception as exc:
        if os.environ.get("JERKPLAN_DEBUG"):
            raise
        print_error(
            "bug",
            f"internal error {type(exc).__name__}: {exc} (a bug in jerkplan; please report "
            "it with the command; JERKPLAN_DEBUG=1 shows the traceback)",
        )
        raise typer.Exit(int(ExitCode.BUG)) from None


def guarded(function: Callable[[], None]) -> None:
    """Run a command body: a `JerkplanError` it raises becomes its message and exit code."""
    with user_errors():
        function()


LOG_EVERY_S = 10.0
"""Off a terminal (a pipe, a CI log), a progress line at least this often, in seconds."""


def generation_bar(
    quiet: bool, total: int, fields: str, show: Callable[[Stats], dict[str, str]]
) -> tuple[Callable[[Stats], None] | None, Callable[[], None]]:
    """A run's progress over generations: a transient rich bar on a terminal, elsewhere a
    line on stderr every `LOG_EVERY_S` seconds (a long run in a log is not silent).

    total: the most generations the run's stop rules allow (the bar's end).
    fields: a rich template of the per-generation text (``{task.fields[NAME]}``); show maps a
    generation's statistics (with a ``generation`` number) to those NAMEs. Returns the
    per-generation callback (None when quiet) and the function that stops the bar.
    """
    if quiet:
        return None, lambda: None
    if not stdout.is_terminal:
        return _log_lines(total, fields, show), lambda: None
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    progress = Progress(
        TextColumn("generation"),
        MofNCompleteColumn(),
        BarColumn(),
        TextColumn(fields),
        TimeElapsedColumn(),
        console=stdout,
        transient=True,
    )
    names = [part.split("]", 1)[0] for part in fields.split("{task.fields[")[1:]]
    blanks: dict[str, Any] = dict.fromkeys(names, "-")  # rich takes them as **fields
    task = progress.add_task("generations", total=total, **blanks)
    progress.start()

    def update(stats: Stats) -> None:
        values: dict[str, Any] = dict(show(stats))
        progress.update(task, completed=stats.generation, **values)

    return update, progress.stop


def _log_lines(
    total: int, fields: str, show: Callable[[Stats], dict[str, str]]
) -> Callable[[Stats], None]:
    """The per-generation callback off a terminal: ``generation G/T <fields> (S s)`` on
    stderr when `LOG_EVERY_S` seconds have passed since the start or the last line."""
    started = time.perf_counter()
    last = [started]

    def update(stats: Stats) -> None:
        now = time.perf_counter()
        if now - last[0] < LOG_EVERY_S:
            return
        last[0] = now
        text = fields
        for name, value in show(stats).items():
            text = text.replace(f"{{task.fields[{name}]}}", value)
        stderr.print(
            f"generation {stats.generation}/{total} {text} ({now - started:.0f} s)",
            markup=False,
        )

    return update
