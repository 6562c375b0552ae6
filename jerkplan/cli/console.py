"""The terminal side: consoles, and turning jerkplan's errors into a message and exit code."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

import typer
from rich.console import Console
from rich.markup import escape

from jerkplan.errors import ExitCode, JerkplanError

stdout = Console(highlight=False)
stderr = Console(stderr=True, highlight=False, soft_wrap=True)


@contextmanager
def user_errors() -> Iterator[None]:
    """Show a `JerkplanError` as one line on stderr and exit with its code; no traceback."""
    try:
        yield
    except JerkplanError as exc:
        stderr.print(f"[bold red]{exc.label}:[/] {escape(str(exc))}")
        raise typer.Exit(int(exc.exit_code)) from None
    except KeyboardInterrupt:  # a stop signal before there was anything to keep
        stderr.print(
            "[bold red]interrupted:[/] stopped before a result was computed; nothing written"
        )
        raise typer.Exit(int(ExitCode.INTERRUPTED)) from None


def guarded(function: Callable[[], None]) -> None:
    """Run a command body: a `JerkplanError` it raises becomes its message and exit code."""
    with user_errors():
        function()
