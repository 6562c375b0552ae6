"""The ``jerkplan`` command line: thin commands that hand off to plain functions."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from jerkplan import __version__
from jerkplan.cli.console import guarded, stderr, stdout
from jerkplan.cli.describe import problem_tables, result_table

if TYPE_CHECKING:
    from jerkplan.robot.catalog import RobotEntry

app = typer.Typer(
    name="jerkplan",
    help="Global minimum-jerk trajectories for free-floating space manipulators.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)

ConfigArg = Annotated[
    Path, typer.Argument(help="Problem file (YAML).", dir_okay=False, show_default=False)
]
OutputOpt = Annotated[
    Path, typer.Option("-o", "--output", help="Trajectory CSV to write; the JSON goes beside it.")
]
PlotsOpt = Annotated[bool, typer.Option("--plots/--no-plots", help="Also write PNG figures.")]


def _version(value: bool) -> None:
    if value:
        stdout.print(f"jerkplan {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Show version.")
    ] = False,
) -> None:
    """Plan minimum-jerk joint trajectories of an arm on a free-floating spacecraft."""


def _plots(csv_path: Path, out_dir: Path | None = None) -> None:
    from jerkplan.output.plots import write_plots
    from jerkplan.output.result_reader import read_result

    result = read_result(csv_path)
    report = write_plots(result, out_dir if out_dir is not None else csv_path.parent)
    for path in report.written:
        stdout.print(f"wrote {path}")
    for name, reason in report.skipped:
        stdout.print(f"skipped {name}: {reason}")


@app.command()
def validate(
    config: ConfigArg,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the filled-in problem as JSON instead.")
    ] = False,
) -> None:
    """Load the problem and its robot and print what was understood; nothing is solved."""

    def body() -> int:
        from jerkplan.problem.loader import load_problem

        problem = load_problem(config)
        if as_json:
            stdout.print_json(json.dumps(problem.config))
        else:
            stdout.print(problem_tables(problem))
            stdout.print(f"[green]{config} is valid[/]")
        return 0

    guarded(body)


@app.command()
def evaluate(
    config: ConfigArg,
    knots: Annotated[
        Path,
        typer.Option(help="Knots file: YAML/JSON with q and v (m rows of n), or a result.json."),
    ],
    output: OutputOpt = Path("result.csv"),
    plots: PlotsOpt = False,
) -> None:
    """Judge a given knot set against every limit and write its CSV and JSON; no search."""

    def body() -> int:
        from jerkplan.planning.pipeline import write_trajectory
        from jerkplan.problem.knots_file import load_knots
        from jerkplan.problem.loader import load_problem

        started = time.perf_counter()
        problem = load_problem(config)
        x = load_knots(knots, problem)
        written = write_trajectory(problem, x, output, command="evaluate", started=started)
        status = written.summary["status"]
        stdout.print(result_table(problem, written.report, status))
        stdout.print(f"wrote {written.csv_path} and {written.json_path}")
        if plots:
            _plots(written.csv_path)
        return 0 if status == "feasible" else 3

    guarded(body)


@app.command()
def plot(
    result: Annotated[Path, typer.Argument(help="A trajectory CSV written by jerkplan.")],
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Folder for the PNGs (default: the CSV's)."),
    ] = None,
) -> None:
    """Draw a result's figures as PNGs (reads the JSON beside the CSV when present)."""

    def body() -> int:
        _plots(result, output)
        return 0

    guarded(body)


def _robot_reference(entry: RobotEntry) -> str:
    if entry.source == "example-robot-data":
        return f"example: {entry.name}"
    return f"urdf: {entry.path}"


@app.command()
def robots() -> None:
    """List the bundled URDFs and the example-robot-data robots a problem file can name."""

    def body() -> int:
        from rich.table import Table

        from jerkplan.robot.catalog import list_robots

        table = Table(title="robots", title_justify="left")
        for column in ("name", "problem file entry", "joints", "source"):
            table.add_column(column)
        for entry in list_robots():
            joints = "-" if entry.n_joints is None else str(entry.n_joints)
            table.add_row(entry.name, _robot_reference(entry), joints, entry.source)
        stdout.print(table)
        return 0

    guarded(body)


def main() -> None:
    """Console entry point."""
    try:
        app()
    except KeyboardInterrupt:
        stderr.print("interrupted")
        raise SystemExit(130) from None
