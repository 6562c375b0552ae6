"""The ``jerkplan`` command line: thin commands that hand off to plain functions."""

from __future__ import annotations

import contextlib
import functools
import json
import time
from collections.abc import Callable, Sequence
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape
from rich.text import Text

from jerkplan.cli.console import (
    ClickException,
    NoArgsIsHelpError,
    UsageError,
    generation_bar,
    guarded,
    print_error,
    stdout,
)
from jerkplan.cli.describe import knots_table, problem_tables, result_table
from jerkplan.cli.signals import Interrupts, handle_interrupts, ignore_from_now_on
from jerkplan.cli.sweep import sweep as _sweep_command
from jerkplan.errors import (
    ExitCode,
    InfeasibleProblemError,
    InputError,
    RunInterruptedError,
    SolverError,
)
from jerkplan.output.paths import check_output_paths
from jerkplan.version import __version__

if TYPE_CHECKING:
    from jerkplan.api import Solution
    from jerkplan.ga.settings import GASettings
    from jerkplan.ga.types import GenerationStats
    from jerkplan.output.result_data import ResultData
    from jerkplan.planning.report import TrajectoryReport
    from jerkplan.planning.solve import SolveOptions
    from jerkplan.problem.model import FloatArray, Problem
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
JsonOpt = Annotated[
    bool, typer.Option("--json", help="Print the summary as one JSON document (no tables).")
]
AnimateOpt = Annotated[
    bool,
    typer.Option("--animate", help="Also write motion.gif: the arm and spacecraft, animated."),
]
FramesOpt = Annotated[
    int | None,
    typer.Option(
        "--frames", min=2, max=400, show_default=False, help="Frames of motion.gif (default 36)."
    ),
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        metavar="PATH=VALUE",
        help="Override a field of the problem file (repeatable): task.knots=3, "
        "limits.tau=[2, 2.5], limits.v.upper[1]=1.5, robot.spacecraft.mass=120.",
        show_default=False,
    ),
]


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


def _plots(
    result: ResultData,
    out_dir: Path | None = None,
    *,
    figures: bool = True,
    animate: bool = False,
    frames: int | None = None,
) -> None:
    """Draw ``result``'s figures (and with ``animate`` its motion.gif) into ``out_dir``
    (default: its CSV's folder) and say so. A result that cannot feed the GIF raises
    InputError before any file is written."""
    from jerkplan.output.plots import write_plots
    from jerkplan.output.plots.motion_data import missing_motion

    folder = out_dir if out_dir is not None else result.csv_path.parent
    if animate and (reason := missing_motion(result)) is not None:
        raise InputError(f"--animate: cannot draw the motion: {reason}", file=result.csv_path)
    if figures:
        report = write_plots(result, folder)
        for path in report.written:
            stdout.print(Text(f"wrote {path}"))
        for name, reason in report.skipped:
            stdout.print(Text(f"skipped {name}: {reason}"))
    if animate:
        from jerkplan.output.plots.animation import write_result_gif

        stdout.print(Text(f"wrote {write_result_gif(result, folder, frames=frames)}"))


@app.command()
def validate(
    config: ConfigArg,
    overrides: SetOpt = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the filled-in problem as JSON instead.")
    ] = False,
) -> None:
    """Load the problem and its robot and print what was understood; nothing is solved."""

    def body() -> None:
        from jerkplan.api import load_problem

        problem = load_problem(config, overrides or ())
        if as_json:
            typer.echo(json.dumps(problem.config, indent=2))
        else:
            stdout.print(problem_tables(problem))
            stdout.print(Text(f"{config} is valid", style="green"))

    guarded(body)


def _progress_callback(
    quiet: bool, total: int
) -> tuple[Callable[[GenerationStats], None] | None, Callable[[], None]]:
    """The GA's progress bar: its best objective and whether that is feasible."""

    def show(stats: GenerationStats) -> dict[str, str]:
        feasible = "feasible" if stats.best_violation <= 0.0 else "infeasible"
        return {"best": f"{stats.best_objective:.6g}", "feasible": feasible}

    return generation_bar(quiet, total, "best {task.fields[best]} {task.fields[feasible]}", show)


def _infeasible_message(report: TrajectoryReport) -> str:
    """Which limits the written trajectory breaks, and by how much, in one line."""
    broken = [
        f"{limit.kind} by {-limit.worst_margin:.4g} {limit.unit}"
        for limit in report.limits
        if limit.violated
    ]
    return "no trajectory met every limit; the least-violating one breaks " + ", ".join(broken)


_STOP_TEXT = {
    "certified": "the LP optimum meets every limit (certified global optimum; no search)",
    "kinematically-infeasible": "no knots meet the kinematic limits (no search)",
    "target-gap": "within ga.target_gap of the certified lower bound",
    "target": "reached ga.target",
    "stall": "no improvement for ga.stall_generations generations or ga.stall_evaluations "
    "evaluations",
    "generations": "ran ga.generations generations",
    "time-limit": "the --time-limit ran out",
    "max-evaluations": "the --max-evaluations budget ran out",
    "interrupted": "interrupted",
}
"""What each ``stop_reason`` of result.json means, for the table."""


def _kept_message(
    solution: Solution, interrupts: Interrupts, csv_path: Path, json_path: Path
) -> str:
    """What a stop signal left on disk, in one line."""
    files = f"{csv_path} and {json_path}"
    by = f"stopped by {interrupts.first or 'SIGINT'}"
    if solution.interrupted:
        return f"{by}: the best trajectory so far is kept in {files}, marked interrupted"
    return f"{by} after the work was done: the complete result is kept in {files}"


def _finish(
    solution: Solution,
    output: Path,
    *,
    quiet: bool,
    plots: bool,
    interrupts: Interrupts | None = None,
    animate: bool = False,
    frames: int | None = None,
    as_json: bool = False,
) -> None:
    """Write ``solution``, print its table, draw its figures; raise the error its status names.

    Called outside `Interrupts.raising`: a stop signal cannot cut the write short.
    """
    interrupts = interrupts if interrupts is not None else Interrupts()
    written = solution.write(output)
    problem, outcome = solution.problem, solution.outcome
    lower_bound = solution.bound.value if solution.bound is not None else None
    if not quiet and not as_json:
        stdout.print(
            result_table(
                problem,
                written.report,
                written.summary.status,
                lower_bound=lower_bound,
                certified=solution.certified,
            )
        )
        if outcome is not None:
            stdout.print(knots_table(problem, solution.x, "inter-knots"))
            stdout.print(f"stopped: {_STOP_TEXT.get(outcome.stop_reason, outcome.stop_reason)}")
    if not as_json:
        stdout.print(f"wrote {escape(str(written.csv_path))} and {escape(str(written.json_path))}")
    stopped = solution.interrupted or interrupts.interrupted
    figures: list[str] = []
    if (plots or animate) and not stopped:
        with stdout.capture() if as_json else contextlib.nullcontext() as captured:
            _plots(written.result, figures=plots, animate=animate, frames=frames)
        if captured is not None:
            lines = captured.get().splitlines()
            figures = [line.removeprefix("wrote ") for line in lines if line.startswith("wrote ")]
    if as_json:
        from jerkplan.cli.json_output import emit, result_document

        infeasible = written.summary.status != "feasible" or (
            outcome is not None and outcome.kinematically_infeasible
        )
        code = (
            ExitCode.INTERRUPTED
            if stopped
            else (ExitCode.INFEASIBLE if infeasible else ExitCode.OK)
        )
        emit(result_document(written, int(code), figures))
    if stopped:
        raise RunInterruptedError(
            _kept_message(solution, interrupts, written.csv_path, written.json_path)
        )
    if outcome is not None and outcome.kinematically_infeasible:
        raise InfeasibleProblemError(
            f"{outcome.bound.message} (the GA was not run; the baseline trajectory is written, "
            "marked infeasible)"
        )
    if written.summary.status != "feasible":
        raise InfeasibleProblemError(_infeasible_message(written.report))


def _checked_settings(problem: Problem, options: SolveOptions) -> GASettings:
    """The GA settings with the command-line options applied; a bad option is an InputError."""
    from pydantic import ValidationError

    from jerkplan.planning.solve import effective_settings

    try:
        return effective_settings(problem, options)
    except ValidationError as exc:
        error = exc.errors(include_url=False)[0]
        name = str(error["loc"][0]) if error["loc"] else "option"
        message = str(error["msg"]).replace("Input should be", "expected")
        raise InputError(f"{message}, found {error.get('input')!r}", field=f"--{name}") from None


@app.command()
def solve(
    config: ConfigArg,
    output: OutputOpt = Path("result.csv"),
    seed: Annotated[int | None, typer.Option(help="Override ga.seed.")] = None,
    generations: Annotated[int | None, typer.Option(min=1, help="Override ga.generations.")] = None,
    population: Annotated[int | None, typer.Option(min=2, help="Override ga.population.")] = None,
    max_memory: Annotated[
        str | None,
        typer.Option(
            help="Memory budget (512MB, 8GB); default $JERKPLAN_MAX_MEMORY, else 4GB or half "
            "the machine's memory."
        ),
    ] = None,
    plots: PlotsOpt = False,
    animate: AnimateOpt = False,
    frames: FramesOpt = None,
    polish: Annotated[
        bool, typer.Option("--polish/--no-polish", help="Refine the GA's best by SLP.")
    ] = True,
    force_search: Annotated[
        bool,
        typer.Option(
            "--force-search",
            help="Run the GA even when the LP optimum meets every limit (it is then the answer).",
        ),
    ] = False,
    time_limit: Annotated[
        float | None,
        typer.Option(
            "--time-limit",
            min=0.0,
            help="Stop after this many seconds (the result then depends on the machine).",
        ),
    ] = None,
    max_evaluations: Annotated[
        int | None,
        typer.Option(
            "--max-evaluations",
            min=1,
            help="Stop after this many trajectory evaluations (GA, restoration and polish).",
        ),
    ] = None,
    knots: Annotated[
        Path | None,
        typer.Option(
            "--knots",
            dir_okay=False,
            help="Warm start: a knots file (as for evaluate) to restore, polish and seed from.",
        ),
    ] = None,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="No progress bar, no tables.")
    ] = False,
    overrides: SetOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Bound, search the knots with the GA, polish; write the trajectory CSV and JSON summary."""

    def body() -> None:
        from jerkplan.api import load_problem
        from jerkplan.api import solve as solve_problem
        from jerkplan.planning.solve import SolveOptions
        from jerkplan.problem.budget import budget_from, check_memory

        with handle_interrupts() as interrupts:
            check_output_paths(output, inputs=(config,) if knots is None else (config, knots))
            with interrupts.raising():
                problem = load_problem(config, overrides or ())
            options = SolveOptions(seed=seed, generations=generations, population=population)
            settings = _checked_settings(problem, options)
            check_memory(
                problem, budget_from(max_memory), population=settings.population, polish=polish
            )
            if problem.has_front:  # several objectives: a Pareto front (jerkplan/cli/front.py)
                from jerkplan.cli.front import solve_front_command

                solve_front_command(
                    problem,
                    output,
                    seed=seed,
                    generations=generations,
                    population=population,
                    polish=polish,
                    quiet=quiet,
                    # --animate alone also draws the front's figure (front.py draws on plots)
                    plots=plots or animate,
                    draw_plots=functools.partial(
                        _plots, figures=plots, animate=animate, frames=frames
                    ),
                    interrupts=interrupts,
                    as_json=as_json,
                )
                return
            with interrupts.raising():
                on_generation, stop = _progress_callback(quiet or as_json, settings.generations)
                try:
                    solution = solve_problem(
                        problem,
                        seed=seed,
                        generations=generations,
                        population=population,
                        polish=polish,
                        force_search=force_search,
                        time_limit=time_limit,
                        max_evaluations=max_evaluations,
                        knots=knots,
                        on_generation=on_generation,
                    )
                finally:
                    stop()
            _finish(
                solution,
                output,
                quiet=quiet,
                plots=plots,
                interrupts=interrupts,
                animate=animate,
                frames=frames,
                as_json=as_json,
            )

    guarded(body)


def _knots_source(knots: Path | None, front: Path | None, pick: int | None) -> Path:
    """Check that exactly one of --knots and --front (with --pick) is given."""
    from jerkplan.errors import InputError

    if (knots is None) == (front is None):
        raise InputError(
            "give exactly one of --knots FILE and --front FILE --pick K", field="--knots"
        )
    if front is not None and pick is None:
        raise InputError("--front needs --pick K, the point to write", field="--pick")
    if front is None and pick is not None:
        raise InputError("--pick needs --front FILE", field="--front")
    return knots if knots is not None else front  # type: ignore[return-value]


@app.command()
def evaluate(
    config: ConfigArg,
    knots: Annotated[
        Path | None,
        typer.Option(help="Knots file: YAML/JSON with q and v (m rows of n), or a result.json."),
    ] = None,
    output: OutputOpt = Path("result.csv"),
    plots: PlotsOpt = False,
    animate: AnimateOpt = False,
    frames: FramesOpt = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No table.")] = False,
    overrides: SetOpt = None,
    front: Annotated[
        Path | None,
        typer.Option(help="A front CSV written by solve (<stem>-front.csv); use with --pick."),
    ] = None,
    pick: Annotated[
        int | None, typer.Option(min=0, help="The front's point to write (its 'point' column).")
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Judge a given knot set against every limit and write its CSV and JSON; no search."""

    def body() -> None:
        from jerkplan.api import evaluate as evaluate_knots
        from jerkplan.api import load_problem
        from jerkplan.problem.budget import budget_from, check_memory

        source = _knots_source(knots, front, pick)
        with handle_interrupts() as interrupts:
            check_output_paths(output, inputs=(config, source))
            with interrupts.raising():
                problem = load_problem(config, overrides or ())
                chosen: Path | FloatArray = source
                if front is not None and pick is not None:
                    from jerkplan.output.front import pick_knots

                    chosen = pick_knots(front, problem, pick)
                check_memory(problem, budget_from(None), population=1, polish=False, bound=False)
                solution = evaluate_knots(problem, chosen)
            _finish(
                solution,
                output,
                quiet=quiet,
                plots=plots,
                interrupts=interrupts,
                animate=animate,
                frames=frames,
                as_json=as_json,
            )

    guarded(body)


@app.command()
def bound(
    config: ConfigArg,
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Also write the bound's trajectory CSV and JSON."),
    ] = None,
    overrides: SetOpt = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No knots table.")] = False,
    as_json: JsonOpt = False,
    plots: PlotsOpt = False,
) -> None:
    """Solve the kinematic relaxation exactly: a certified lower bound on any solve result."""

    def body() -> None:
        from jerkplan.api import Solution, load_problem, lower_bound
        from jerkplan.problem.budget import budget_from, check_memory
        from jerkplan.trajectory.objectives import OBJECTIVE_UNITS

        started = time.perf_counter()
        if output is not None:
            check_output_paths(output, inputs=(config,))
        problem = load_problem(config, overrides or ())
        check_memory(problem, budget_from(None), population=0, polish=False)
        result = lower_bound(problem)
        if result.status == "infeasible":
            raise InfeasibleProblemError(result.message)
        if result.status != "optimal" or result.x is None or result.value is None:
            raise SolverError(f"the bound could not be certified: {result.message}")
        unit = OBJECTIVE_UNITS[problem.objective]
        if not as_json:
            stdout.print(f"lower bound {result.value:.10g} {unit} ({problem.objective})")
        if not (quiet or as_json):
            stdout.print(knots_table(problem, result.x, "knots attaining the bound"))
        if output is None and as_json:
            from jerkplan.cli.json_output import bound_document, emit

            emit(bound_document(problem, result, unit, certified=None, files=None))
        if output is not None:
            solution = Solution(problem, result.x, "bound", bound=result, started=started)
            written = solution.write(output)
            if plots:
                with stdout.capture() if as_json else contextlib.nullcontext():
                    _plots(written.result)
            if as_json:
                from jerkplan.cli.json_output import bound_document, emit

                files = (written.csv_path, written.json_path)
                emit(
                    bound_document(problem, result, unit, certified=solution.certified, files=files)
                )
                return
            verdict = (
                "meets every limit: the global optimum"
                if solution.certified
                else ("breaks a torque or base limit: a bound, not a plan")
            )
            stdout.print(f"the bound's trajectory {verdict}")
            stdout.print(
                f"wrote {escape(str(written.csv_path))} and {escape(str(written.json_path))}"
            )

    guarded(body)


@app.command()
def plot(
    result: Annotated[
        Path, typer.Argument(help="A trajectory CSV written by jerkplan, or a sweep's runs.csv.")
    ],
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Folder for the PNGs (default: the CSV's)."),
    ] = None,
    animate: AnimateOpt = False,
    frames: FramesOpt = None,
) -> None:
    """Draw a result's figures as PNGs (reads the JSON beside the CSV when present); for a
    sweep's runs.csv, its summary figure sweep.png."""

    def body() -> None:
        from jerkplan.batch.manifest import is_manifest, read_manifest
        from jerkplan.output.result_reader import read_result

        if is_manifest(result):  # a sweep's runs.csv: its summary figure
            from jerkplan.output.plots.sweep import write_sweep_figure

            if animate:
                raise InputError(
                    "animates one trajectory: give a run's CSV, not a sweep's runs.csv",
                    file=result,
                    field="--animate",
                )

            manifest = read_manifest(result)
            folder = output if output is not None else result.parent
            written = write_sweep_figure(manifest.axis_keys, list(manifest.rows), folder)
            stdout.print(f"wrote {escape(str(written))}")
            return
        _plots(read_result(result), output, animate=animate, frames=frames)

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

    def body() -> None:
        from jerkplan.output.json_schemas import schema_text

        typer.echo(schema_text(which.value), nl=False)

    guarded(body)


def _robot_reference(entry: RobotEntry) -> str:
    if entry.source == "example-robot-data":
        return f"example: {entry.name}"
    return f"urdf: {entry.path}"


@app.command()
def robots(as_json: JsonOpt = False) -> None:
    """List the bundled URDFs and the example-robot-data robots a problem file can name."""

    def body() -> None:
        from rich.table import Table

        from jerkplan.robot.catalog import list_robots

        if as_json:
            from jerkplan.cli.json_output import emit, robots_document

            emit(robots_document(list_robots(), _robot_reference))
            return

        table = Table(title="robots", title_justify="left")
        for column in ("name", "problem file entry", "joints", "source"):
            table.add_column(column)
        for entry in list_robots():
            joints = "-" if entry.n_joints is None else str(entry.n_joints)
            table.add_row(Text(entry.name), Text(_robot_reference(entry)), joints, entry.source)
        stdout.print(table)

    guarded(body)


app.command()(_sweep_command)


def run(args: Sequence[str] | None = None) -> int:
    """The command line on ``args`` (default ``sys.argv[1:]``); returns the exit code.

    SIGINT and SIGTERM are handled for the whole command (`jerkplan.cli.signals`), and a
    command-line mistake is one line on stderr with exit 2, like any other bad input.
    """
    with handle_interrupts() as interrupts:
        try:
            with interrupts.raising():  # a command with its own block narrows this down
                result = app(args=args, prog_name="jerkplan", standalone_mode=False)
        except NoArgsIsHelpError as exc:
            if exc.ctx is not None:
                stdout.print(exc.ctx.get_help(), markup=False, highlight=False)
            return int(ExitCode.INPUT)
        except ClickException as exc:
            command = exc.ctx.command_path if isinstance(exc, UsageError) and exc.ctx else ""
            hint = f" (see '{command} --help')" if command else ""
            print_error("error", f"{exc.format_message()}{hint}")
            return int(ExitCode.INPUT) if exc.exit_code == 2 else int(exc.exit_code)
        except typer.Abort:
            return int(ExitCode.INTERRUPTED)
        code = result if isinstance(result, int) else 0
        if interrupts.interrupted and code == 0:
            return int(ExitCode.INTERRUPTED)  # a quick command that ran to its end
        return code


def main() -> None:
    """Console entry point."""
    try:
        code = run()
    finally:
        ignore_from_now_on()  # the process is ending: a late signal has nothing to stop
    raise SystemExit(code)
