"""``jerkplan export``: a result in a format a controller, MoveIt or MATLAB reads."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape

from jerkplan.cli.console import guarded, stderr, stdout

if TYPE_CHECKING:
    from jerkplan.api import Exported

FORMAT_HELP = (
    "ros2 (trajectory_msgs/JointTrajectory YAML), ros2-goal (control_msgs/FollowJointTrajectory"
    " goal), moveit (moveit_msgs/RobotTrajectory), coefficients (the exact polynomials, JSON),"
    " mat (MATLAB: samples and polynomials)."
)


KIND_NAMES = {"q": "position", "v": "velocity", "a": "acceleration"}

RateOpt = Annotated[
    float,
    typer.Option("--rate", help="Points per second of the ros2, ros2-goal and moveit grid."),
]


def export(
    result: Annotated[
        Path, typer.Argument(help="A trajectory CSV written by jerkplan (its JSON beside it).")
    ],
    format: Annotated[str, typer.Option("--format", "-f", help=FORMAT_HELP)],
    rate: RateOpt = 100.0,
    output: Annotated[
        Path | None,
        typer.Option(
            "-o", "--output", help="File to write (default: <stem>-<format>.<ext> beside it)."
        ),
    ] = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print what was written as one JSON document.")
    ] = False,
) -> None:
    """Export a result for a robot's pipeline; for the sampled formats, check the rate at which a
    controller's quintic re-interpolation of the points keeps every joint limit."""

    def body() -> None:
        from jerkplan.api import export_result

        say_exported(export_result(result, format, output, rate), rate, as_json=as_json)

    guarded(body)


def say_exported(written: Exported, rate: float, *, as_json: bool = False) -> None:
    """Print what an export wrote (or, with ``as_json``, one JSON document) and, for the
    sampled formats, whether a controller's re-interpolation at ``rate`` keeps the limits;
    a warning on stderr when it does not."""
    check = written.rate_check
    if as_json:
        document = {
            "file": str(written.path),
            "format": written.format,
            "points": written.points,
            "rate_hz": rate if check is not None else None,
            "reinterpolation": None
            if check is None
            else {
                "kept": check.kept,
                "worst_relative_excess": check.worst,
                "kind": check.kind,
                "joint": check.joint,
                "time_s": check.time,
                "safe_rate_hz": written.safe_rate,
            },
        }
        stdout.print_json(json.dumps(document))
    else:
        extra = "" if written.points is None else f" ({written.points} points at {rate:g} Hz)"
        stdout.print(f"wrote {escape(str(written.path))}{extra}")
    if check is None:
        return
    if written.status != "feasible":
        stderr.print(
            f"warning: the result is {written.status}: the plan itself breaks a limit; the "
            "rate check covers only what a controller's re-interpolation adds",
            markup=False,
        )
    safe = (
        "no rate up to 1 kHz does"
        if written.safe_rate is None
        else f"every rate from {written.safe_rate} Hz up to 1 kHz does"
    )
    if not check.kept:
        stderr.print(
            f"warning: at {rate:g} Hz a controller's quintic re-interpolation exceeds the "
            f"{KIND_NAMES.get(str(check.kind), check.kind)} limit of {check.joint} by "
            f"{check.worst:.2e} of the limit at t = {check.time:.3f} s; {safe}",
            markup=False,
        )
    elif not as_json:
        stdout.print(
            f"a controller's quintic re-interpolation adds no excess over a joint limit at "
            f"{rate:g} Hz; {safe}"
        )


def check_formats(formats: list[str] | None) -> list[str]:
    """The ``--export`` values, each a known format (a typer callback: exit 2 otherwise)."""
    from jerkplan.api import EXPORT_FORMATS

    given = list(formats or [])  # typer < 0.17 hands the result to a list converter
    for name in given:
        if name not in EXPORT_FORMATS:
            raise typer.BadParameter(f"'{name}': expected one of {', '.join(EXPORT_FORMATS)}")
    return given


ExportOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--export",
        callback=check_formats,
        show_default=False,
        help="Also export the result (repeatable): ros2, ros2-goal, moveit, coefficients, mat.",
    ),
]
