"""The ``jerkplan`` command line: thin commands that hand off to plain functions."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from jerkplan import __version__
from jerkplan.cli.console import EXIT_INTERRUPTED, guarded, stderr, stdout
from jerkplan.cli.describe import knots_table, problem_tables, result_table

if TYPE_CHECKING:
    from jerkplan.ga.types import GenerationStats
    from jerkplan.output.result_data import ResultData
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


def _plots(result: ResultData, out_dir: Path | None = None) -> None:
    """Draw ``result``'s figures into ``out_dir`` (default: its CSV's folder) and say so."""
    from jerkplan.output.plots import write_plots

    report = write_plots(result, out_dir if out_dir is not None else result.csv_path.parent)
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


def _progress_callback(
    quiet: bool, total: int
) -> tuple[Callable[[GenerationStats], None] | None, Callable[[], None]]:
    """A rich progress bar on a terminal; nothing when quiet or not a terminal."""
    if quiet or not stdout.is_terminal:
        return None, lambda: None
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    progress = Progress(
        TextColumn("generation"),
        MofNCompleteColumn(),
        BarColumn(),
        TextColumn("best {task.fields[best]}"),
        TextColumn("{task.fields[feasible]}"),
        TimeElapsedColumn(),
        console=stdout,
        transient=True,
    )
    task = progress.add_task("ga", total=total, best="-", feasible="")
    progress.start()

    def update(stats: GenerationStats) -> None:
        feasible = "feasible" if stats.best_violation <= 0.0 else "infeasible"
        progress.update(
            task,
            completed=stats.generation,
            best=f"{stats.best_objective:.6g}",
            feasible=feasible,
        )

    return update, progress.stop


@app.command()
def solve(
    config: ConfigArg,
    output: OutputOpt = Path("result.csv"),
    seed: Annotated[int | None, typer.Option(help="Override ga.seed.")] = None,
    generations: Annotated[int | None, typer.Option(min=1, help="Override ga.generations.")] = None,
    population: Annotated[int | None, typer.Option(min=2, help="Override ga.population.")] = None,
    plots: PlotsOpt = False,
    polish: Annotated[
        bool, typer.Option("--polish/--no-polish", help="Refine the GA's best by SLP.")
    ] = True,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    """Search the knots with the GA, polish, and write the trajectory CSV and JSON summary."""

    def body() -> int:
        from jerkplan.output.writer import write_trajectory
        from jerkplan.planning.solve import (
            SolveOptions,
            effective_settings,
            ga_summary,
            solve_extra,
            solve_problem,
        )
        from jerkplan.problem.loader import load_problem

        started = time.perf_counter()
        problem = load_problem(config)
        options = SolveOptions(
            seed=seed, generations=generations, population=population, polish=polish
        )
        settings = effective_settings(problem, options)
        on_generation, stop = _progress_callback(quiet, settings.generations)
        try:
            outcome = solve_problem(problem, options, on_generation)
        finally:
            stop()
        written = write_trajectory(
            problem,
            outcome.x,
            output,
            command="solve",
            started=started,
            interrupted=outcome.interrupted,
            ga=ga_summary(outcome),
            lower_bound=outcome.bound.value,
            certified=outcome.certified,
            extra=solve_extra(outcome),
        )
        status = written.summary.status
        if outcome.kinematically_infeasible:
            stderr.print(
                f"infeasible: {outcome.bound.message} (the GA was not run; the baseline "
                "trajectory is written, marked infeasible)"
            )
        if not quiet:
            stdout.print(
                result_table(
                    problem,
                    written.report,
                    status,
                    lower_bound=outcome.bound.value,
                    certified=outcome.certified,
                )
            )
            stdout.print(knots_table(problem, outcome.x, "inter-knots"))
        stdout.print(f"wrote {written.csv_path} and {written.json_path}")
        if plots and not outcome.interrupted:
            _plots(written.result)
        if outcome.interrupted:
            return EXIT_INTERRUPTED
        return 0 if status == "feasible" else 3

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
        from jerkplan.output.writer import write_trajectory
        from jerkplan.problem.knots_file import load_knots
        from jerkplan.problem.loader import load_problem

        started = time.perf_counter()
        problem = load_problem(config)
        x = load_knots(knots, problem)
        written = write_trajectory(problem, x, output, command="evaluate", started=started)
        status = written.summary.status
        stdout.print(result_table(problem, written.report, status))
        stdout.print(f"wrote {written.csv_path} and {written.json_path}")
        if plots:
            _plots(written.result)
        return 0 if status == "feasible" else 3

    guarded(body)


@app.command()
def bound(
    config: ConfigArg,
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Also write the bound's trajectory CSV and JSON."),
    ] = None,
) -> None:
    """Solve the kinematic relaxation exactly: a certified lower bound on any solve result."""

    def body() -> int:
        from jerkplan.bound.lp import kinematic_bound
        from jerkplan.output.writer import write_trajectory
        from jerkplan.problem.loader import load_problem
        from jerkplan.trajectory.objectives import OBJECTIVE_UNITS

        started = time.perf_counter()
        problem = load_problem(config)
        result = kinematic_bound(problem)
        if result.status != "optimal" or result.x is None or result.value is None:
            stderr.print(f"{result.status}: {result.message}")
            return 3 if result.status == "infeasible" else 1
        unit = OBJECTIVE_UNITS[problem.objective]
        stdout.print(f"lower bound {result.value:.10g} {unit} ({problem.objective})")
        stdout.print(knots_table(problem, result.x, "knots attaining the bound"))
        if output is not None:
            from jerkplan.bound.lp import certified as meets_every_limit

            certified = meets_every_limit(problem, result)
            written = write_trajectory(
                problem,
                result.x,
                output,
                command="bound",
                started=started,
                lower_bound=result.value,
                certified=certified,
            )
            verdict = (
                "meets every limit: the global optimum"
                if certified
                else ("breaks a torque or base limit: a bound, not a plan")
            )
            stdout.print(f"the bound's trajectory {verdict}")
            stdout.print(f"wrote {written.csv_path} and {written.json_path}")
        return 0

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
        from jerkplan.output.result_reader import read_result

        _plots(read_result(result), output)
        return 0

    guarded(body)


class SchemaChoice(StrEnum):
    """The files ``jerkplan schema`` describes."""

    problem = "problem"
    result = "result"


@app.command()
def schema(
    which: Annotated[
        SchemaChoice,
        typer.Argument(help="problem: the problem file (YAML); result: result.json."),
    ],
) -> None:
    """Print the JSON Schema of a problem file or of result.json, for editors and scripts."""

    def body() -> int:
        from jerkplan.output.json_schemas import schema_text

        typer.echo(schema_text(which.value), nl=False)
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
