"""What the CLI prints to a narrow console: a path is read by scripts in one line."""

from __future__ import annotations

import io

from rich.console import Console
from rich.table import Table

from jerkplan.cli import console


def _narrow(width: int) -> tuple[Console, io.StringIO]:
    buffer = io.StringIO()
    narrow = console._Console(file=buffer, width=width, highlight=False, soft_wrap=True)
    return narrow, buffer


def test_a_written_path_longer_than_the_console_stays_on_one_line() -> None:
    path = "/tmp/pytest-of-root/pytest-0/popen-gw1/a_long_test_folder_name/whole/sweep.png"
    narrow, buffer = _narrow(40)
    narrow.print(f"wrote {path}")
    assert buffer.getvalue() == f"wrote {path}\n"


def test_the_stdout_console_does_not_wrap_plain_lines() -> None:
    # the module's console is the one the commands print with: it must not wrap either
    assert console.stdout.soft_wrap


def test_a_table_still_fits_a_narrow_console() -> None:
    narrow, buffer = _narrow(40)
    table = Table("name", "value")
    table.add_row("objective", "2.509037 " * 6)
    narrow.print(table)
    assert max(len(line) for line in buffer.getvalue().splitlines()) <= 40
