"""``jerkplan view``: a result's motion as one HTML page that plays it in 3-D."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from jerkplan.cli.console import guarded, stdout


def view(
    result: Annotated[
        Path, typer.Argument(help="A trajectory CSV written by jerkplan (its JSON beside it).")
    ],
    output: Annotated[
        Path | None,
        typer.Option(
            "-o", "--output", help="Page to write (default: <stem>-motion.html beside it)."
        ),
    ] = None,
) -> None:
    """Write a self-contained HTML page that plays the motion in 3-D: the arm, the spacecraft,
    the end-effector path and the limits' worst instants, with play, a time slider and
    #t=SECONDS in the address to show one instant. Works offline, opened from disk."""

    def body() -> None:
        from jerkplan.api import view as write_view

        stdout.print(f"wrote {escape(str(write_view(result, output)))}")

    guarded(body)
