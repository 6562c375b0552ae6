"""The ``jerkplan`` command line: thin commands that hand off to plain functions."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape
from rich.text import Text

from jerkplan.cli.clearance_table import clearance_where
from jerkplan.cli.console import (
    ClickException,
    NoArgsIsHelpError,
    UsageError,
    generation_bar,
    guarded,
    print_error,
    stdout,
)
from jerkplan.cli.describe import front_table, knots_table, problem_tables, result_table
from jerkplan.cli.export import ExportOpt, RateOpt, say_exported
from jerkplan.cli.export import export as _export_command
from jerkplan.cli.signals import Interrupts, handle_interrupts, ignore_from_now_on
from jerkplan.cli.sweep import sweep as _sweep_command
from jerkplan.cli.time_text import diagnosis_lines, time_lines
from jerkplan.cli.view import view as _view_command
from jerkplan.errors import (
    ExitCode,
    InfeasibleProblemError,
    InputError,
    RunInterruptedError,
    SolverError,
)
from jerkplan.version import __version__

if TYPE_CHECKING:
    from jerkplan.api import (
        Figures,
        GenerationRecord,
        OnGeneration,
        Problem,
        Proof,
        RobotDescription,
        RobotEntry,
        ShortestDuration,
        Solution,
        TrajectoryReport,
    )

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
    typer.Option(
        "--animate",
        is_eager=True,  # parsed first, wherever it is given, for --frames' check
        help="Also write motion.gif: the arm and spacecraft, animated.",
    ),
]


def _frames_need_animate(ctx: typer.Context, frames: int | None) -> int | None:
    """--frames sets motion.gif's frames: without --animate it would be dropped unsaid.
    (--animate is eager, so click has parsed it by now.)"""
    if frames is not None and not ctx.params.get("animate", False):
        raise typer.BadParameter("sets the frames of motion.gif: give --animate too")
    return frames


def _speed_needs_animate(ctx: typer.Context, speed: float) -> float:
    """--speed sets how fast motion.gif plays: without --animate it would be dropped."""
    if speed != 1.0 and not ctx.params.get("animate", False):
        raise typer.BadParameter("sets how fast motion.gif plays: give --animate too")
    return speed


FramesOpt = Annotated[
    int | None,
    typer.Option(
        "--frames",
        min=2,
        max=400,
        show_default=False,
        callback=_frames_need_animate,
        help="Frames of motion.gif (default 36; with --animate).",
    ),
]
SpeedOpt = Annotated[
    float,
    typer.Option(
        "--speed",
        min=0.01,
        max=100.0,
        callback=_speed_needs_animate,
        help="motion.gif plays this many times real time (default 1: as long as the motion).",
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


def _print_figures(drawn: Figures) -> None:
    """Say which figures were written and which were skipped, and why."""
    for path in drawn.written:
        stdout.print(Text(f"wrote {path}"))
    for name, reason in drawn.skipped:
        stdout.print(Text(f"skipped {name}: {reason}"))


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
    quiet: bool, total: int, front: bool
) -> tuple[OnGeneration | None, Callable[[], None]]:
    """The search's progress bar: its best objective and whether that is feasible, or for a
    front its size and hypervolume."""

    def show(stats: GenerationRecord) -> dict[str, str]:
        feasible = "feasible" if stats.best_violation <= 0.0 else "infeasible"
        return {"best": f"{stats.best_objective:.6g}", "feasible": feasible}

    def show_front(stats: GenerationRecord) -> dict[str, str]:
        return {"size": str(stats.front_size), "hv": f"{stats.hypervolume:.4g}"}

    if front:
        fields = "front {task.fields[size]} points, hypervolume {task.fields[hv]}"
        return generation_bar(quiet, total, fields, show_front)
    return generation_bar(quiet, total, "best {task.fields[best]} {task.fields[feasible]}", show)


def _infeasible_message(report: TrajectoryReport) -> str:
    """Which limits the written trajectory breaks, and by how much, in one line."""
    broken = [
        f"{limit.kind} by {-limit.worst_margin:.4g} {limit.unit}{clearance_where(limit.pairs)}"
        for limit in report.limits
        if limit.violated
    ]
    return "no trajectory met every limit; the least-violating one breaks " + ", ".join(broken)


_STOP_TEXT = {
    "certified": "the LP optimum meets every limit (certified global optimum; no search)",
    "kinematically-infeasible": "no knots meet the kinematic limits (no search)",
    "target-gap": "within ga.target_gap of the certified lower bound",
    "target": "reached ga.target",
    "proven-gap": "the branch and bound proved the result within its tolerance of the optimum",
    "stall": "no improvement for ga.stall_generations generations or ga.stall_evaluations "
    "evaluations",
    "hypervolume-stall": "the front's hypervolume grew by at most ga.stall_tolerance for "
    "ga.stall_generations generations or ga.stall_evaluations evaluations",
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
    if solution.front is not None:
        return f"{by}: the front so far and its knee are written, marked interrupted"
    if solution.interrupted:
        return f"{by}: the best trajectory so far is kept in {files}, marked interrupted"
    return f"{by} after the work was done: the complete result is kept in {files}"


@dataclass(frozen=True)
class Extras:
    """What ``solve`` and ``evaluate`` write besides the result: figures (``--plots``), the GIF
    (``--animate``, ``--frames``, ``--speed``) and exports (``--export``, ``--rate``)."""

    plots: bool = False
    animate: bool = False
    frames: int | None = None
    speed: float = 1.0
    exports: tuple[str, ...] = ()
    rate: float = 100.0


def _finish(
    solution: Solution,
    output: Path,
    extras: Extras,
    *,
    quiet: bool,
    interrupts: Interrupts | None = None,
    as_json: bool = False,
) -> None:
    """Write ``solution``, print its table, draw its figures and export it (``extras``); raise
    the error its status names.

    Called outside `Interrupts.raising`: a stop signal cannot cut the write short.
    """
    interrupts = interrupts if interrupts is not None else Interrupts()
    written = solution.write(output)
    problem, outcome, front = solution.problem, solution.outcome, solution.front
    lower_bound = solution.bound.value if solution.bound is not None else None
    status = written.summary.status
    if not quiet and not as_json:
        if outcome is not None and outcome.front is not None:
            stdout.print(front_table(problem, outcome))
        stdout.print(
            result_table(
                problem,
                written.report,
                status if front is None else f"{status} (the knee, point {front.knee})",
                lower_bound=lower_bound,
                certified=solution.certified,
                objectives=solution.objective_values if problem.has_front else None,
            )
        )
        if outcome is not None:
            stdout.print(knots_table(problem, solution.x, "inter-knots"))
            stdout.print(f"stopped: {_STOP_TEXT.get(outcome.stop_reason, outcome.stop_reason)}")
        if solution.proof is not None:
            from jerkplan import api

            stdout.print(_proof_text(solution.proof, api.UNITS[problem.objective]))
        for line in time_lines(written.summary.time) + diagnosis_lines(written.summary.diagnosis):
            stdout.print(escape(line))
    if not as_json:
        files = [written.csv_path, written.json_path]
        if written.front_csv is not None:
            files.insert(0, written.front_csv)
        names = [escape(str(path)) for path in files]
        stdout.print(f"wrote {', '.join(names[:-1])} and {names[-1]}")
    stopped = solution.interrupted or interrupts.interrupted
    figures: list[str] = []
    if (extras.plots or extras.animate) and not stopped:
        drawn = solution.plot(
            written,
            figures=extras.plots,
            animate=extras.animate,
            frames=extras.frames,
            speed=extras.speed,
        )
        figures = [str(path) for path in drawn.written]
        if not as_json:
            _print_figures(drawn)
    if not stopped and extras.exports:
        from jerkplan.api import export_result

        for format in extras.exports:
            exported = export_result(written.csv_path, format, rate=extras.rate)
            if not as_json:
                say_exported(exported, extras.rate)
    infeasible = (
        not front.feasible
        if front is not None
        else status != "feasible" or solution.kinematically_infeasible
    )
    if as_json:
        from jerkplan.cli.json_output import emit, result_document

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
        from jerkplan.api import shortest_duration

        duration = shortest_duration(problem)
        hint = (
            ""
            if duration.upper is None
            else f"; the kinematic limits can be met from a total of {duration.upper:.6g} s "
            "(jerkplan bound --shortest)"
        )
        raise InfeasibleProblemError(
            f"{outcome.bound.message} (the GA was not run; the baseline trajectory is written, "
            f"marked infeasible){hint}"
        )
    if front is not None and infeasible:
        raise InfeasibleProblemError(
            "no trajectory met every limit; the least-violating one is written as the front"
        )
    if status != "feasible":
        raise InfeasibleProblemError(_infeasible_message(written.report))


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
    speed: SpeedOpt = 1.0,
    export: ExportOpt = None,
    rate: RateOpt = 100.0,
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
    prove: Annotated[
        bool | None,
        typer.Option(
            "--prove/--no-prove",
            help="Prove a bound that sees the torque limits (branch and bound) and stop the "
            "search once the gap is within 0.1 % (stop proven-gap). Default: beside the search "
            "where the problem allows (one objective, segment-peak-sum or peak, fixed "
            "durations, joint goal, D <= 12, at most 3 joints; else result.json's "
            "proof_skipped says why). --prove also proves, after the search, a problem outside "
            "that rule (the kinematic bound and its gap); --no-prove: no tree, stall as before.",
        ),
    ] = None,
) -> None:
    """Bound, search the knots with the GA, polish; write the trajectory CSV and JSON summary."""

    def body() -> None:
        from jerkplan import api

        with handle_interrupts() as interrupts:
            inputs = (config,) if knots is None else (config, knots)
            api.check_output_paths(output, inputs=inputs)
            with interrupts.raising():
                problem = api.load_problem(config, overrides or ())
            if prove and problem.has_front:
                raise InputError(
                    "expected a one-objective problem: a front has no one optimum to prove",
                    field="--prove",
                )
            if prove and "time" in problem.objectives:
                raise InputError(
                    "expected a jerk objective: the time objective's answer carries its own "
                    "bounds (result.json's time block)",
                    field="--prove",
                )
            settings = api.solve_settings(
                problem, seed=seed, generations=generations, population=population
            )
            api.check_memory(problem, max_memory, population=settings.population, polish=polish)
            with interrupts.raising():
                total = api.generations_at_most(settings, max_evaluations)
                on_generation, stop = _progress_callback(quiet or as_json, total, problem.has_front)
                try:
                    solution = api.solve(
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
                        prove=prove is not False,
                    )
                finally:
                    stop()
                if prove and solution.proof is None:
                    solution = api.prove(solution)
            extras = Extras(plots, animate, frames, speed, tuple(export or ()), rate)
            _finish(solution, output, extras, quiet=quiet, interrupts=interrupts, as_json=as_json)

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
    speed: SpeedOpt = 1.0,
    export: ExportOpt = None,
    rate: RateOpt = 100.0,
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
        from jerkplan import api

        source = _knots_source(knots, front, pick)
        with handle_interrupts() as interrupts:
            api.check_output_paths(output, inputs=(config, source))
            with interrupts.raising():
                problem = api.load_problem(config, overrides or ())
                api.check_memory(problem, population=1, polish=False, bound=False)
                solution = api.evaluate(problem, knots, front=front, pick=pick)
            extras = Extras(plots, animate, frames, speed, tuple(export or ()), rate)
            _finish(solution, output, extras, quiet=quiet, interrupts=interrupts, as_json=as_json)

    guarded(body)


def _shortest_text(duration: ShortestDuration) -> str:
    """One line of `jerkplan bound --shortest`."""
    split = ", ".join(f"{f:.4g}" for f in duration.fractions)
    if duration.upper is None:
        return (
            f"shortest duration: the kinematic limits are not met even at {duration.lower:.6g} s "
            f"(split {split})"
        )
    below = (
        f"{duration.lower:.6g} s infeasible (LP)" if duration.lower > 0 else "feasible down to that"
    )
    proof = (
        "every longer total is feasible too"
        if duration.certified
        else "not monotone: the start or goal moves, or a limit excludes zero"
    )
    return (
        f"shortest duration with the kinematic limits (split {split}): "
        f"{duration.upper:.6g} s feasible at every instant, {below}; {proof}"
    )


def _branch(
    problem: Problem, knots: Path | None, gap: float, nodes: int, as_json: bool, unit: str
) -> dict[str, object]:
    """`bound --branch`: the incumbent (a quiet solve, or --knots), the tree, its lines."""
    from jerkplan import api

    incumbent = api.evaluate(problem, knots) if knots is not None else api.solve(problem)
    if incumbent.status != "feasible":
        raise InfeasibleProblemError("the incumbent breaks a limit: nothing to branch against")
    try:
        proof = api.prove_bound(problem, incumbent, gap, nodes)
    except ValueError as error:
        raise SolverError(str(error)) from error
    if not as_json:
        stdout.print(_proof_text(proof, unit))
    return api.proof_document(proof)


def _proof_text(proof: Proof, unit: str) -> str:
    """What `bound --branch` and `solve --prove` print about the tree."""
    verdict = "proven" if proof.proven else "not proven"
    text = (
        f"proven bound {proof.bound:.10g} {unit} against {proof.incumbent:.10g}: "
        f"gap {100 * proof.gap:.3g} % ({verdict} to {100 * proof.tolerance:.3g} %), "
        f"{proof.nodes} nodes, {proof.open} open"
    )
    if proof.relaxed:
        text += f"; relaxed in the bound: {', '.join(proof.relaxed)}"
    return text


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
    shortest: Annotated[
        bool,
        typer.Option(
            "--shortest",
            help="Also bracket the shortest total duration at which the kinematic limits can "
            "be met, the split of the durations kept.",
        ),
    ] = False,
    branch: Annotated[
        bool,
        typer.Option(
            "--branch",
            help="Also prove a bound that sees the torque limits: branch and bound against "
            "the incumbent of a solve (or of --knots).",
        ),
    ] = False,
    knots: Annotated[
        Path | None,
        typer.Option("--knots", help="With --branch: a feasible knots file or result.json."),
    ] = None,
    gap: Annotated[
        float, typer.Option("--gap", min=0.0, help="With --branch: relative gap to stop at.")
    ] = 1e-3,
    nodes: Annotated[
        int, typer.Option("--nodes", min=1, help="With --branch: boxes bounded at most.")
    ] = 4000,
) -> None:
    """Solve the kinematic relaxation exactly: a certified lower bound on any solve result."""

    def body() -> None:
        from jerkplan import api

        started = time.perf_counter()
        if output is not None:
            api.check_output_paths(output, inputs=(config,))
        problem = api.load_problem(config, overrides or ())
        api.check_memory(problem, population=0, polish=False)
        duration = api.shortest_duration(problem) if shortest else None
        if duration is not None and not as_json:
            stdout.print(_shortest_text(duration))
        result = api.lower_bound(problem)
        if result.status == "infeasible":
            hint = (
                ""
                if duration is None or duration.upper is None
                else (f"; the kinematic limits can be met from a total of {duration.upper:.6g} s")
            )
            raise InfeasibleProblemError(result.message + hint)
        if result.status != "optimal" or result.x is None or result.value is None:
            raise SolverError(f"the bound could not be certified: {result.message}")
        unit = api.UNITS[problem.objective]
        if not as_json:
            stdout.print(f"lower bound {result.value:.10g} {unit} ({problem.objective})")
        if not (quiet or as_json):
            stdout.print(knots_table(problem, result.x, "knots attaining the bound"))
        proof = _branch(problem, knots, gap, nodes, as_json, unit) if branch else None
        if output is None and as_json:
            from jerkplan.cli.json_output import bound_document, emit

            document = bound_document(problem, result, unit, certified=None, files=None)
            emit(document if proof is None else {**document, "proof": proof})
        if output is not None:
            solution = api.bound_solution(problem, result, started)
            written = solution.write(output)
            if plots:
                drawn = api.plot(written.result)
                if not as_json:
                    _print_figures(drawn)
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
        Path,
        typer.Argument(
            help="A trajectory CSV written by jerkplan, a front's <stem>-front.csv, or a "
            "sweep's runs.csv."
        ),
    ],
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Folder for the PNGs (default: the CSV's)."),
    ] = None,
    animate: AnimateOpt = False,
    frames: FramesOpt = None,
    speed: SpeedOpt = 1.0,
) -> None:
    """Draw a result's figures as PNGs (reads the JSON beside the CSV when present); for a
    front's <stem>-front.csv, the front's figures and its picked point's (from <stem>.csv and
    <stem>.json); for a sweep's runs.csv, its summary figure sweep.png."""

    def body() -> None:
        from jerkplan import api, batch

        if batch.is_manifest(result):  # a sweep's runs.csv: its summary figure
            if animate:
                raise InputError(
                    "animates one trajectory: give a run's CSV, not a sweep's runs.csv",
                    file=result,
                    field="--animate",
                )

            written = batch.plot_sweep(result, output)
            stdout.print(f"wrote {escape(str(written))}")
            return
        _print_figures(api.plot(result, output, animate=animate, frames=frames, speed=speed))

    guarded(body)


app.command("export")(_export_command)
app.command("view")(_view_command)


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
        from jerkplan.api import schema_text

        typer.echo(schema_text(which.value), nl=False)

    guarded(body)


def _robot_reference(entry: RobotEntry) -> str:
    if entry.source == "example-robot-data":
        return f"example: {entry.name}"
    return f"urdf: {entry.path}"


@app.command()
def robots(
    name: Annotated[
        str | None,
        typer.Argument(
            help="A robot to describe: its joints, limits and links (a name listed, or a URDF).",
            show_default=False,
        ),
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """List the bundled URDFs and the example-robot-data robots a problem file can name; with
    NAME, describe one: joints and the URDF's limits, links, the default end effector."""

    def body() -> None:
        from rich.table import Table

        from jerkplan.api import describe_robot, list_robots

        if name is not None:
            _describe(describe_robot(name), as_json)
            return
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


def _describe(robot: RobotDescription, as_json: bool) -> None:
    """Print ``robots NAME``: a head, the joints table, the links."""
    from dataclasses import asdict

    from rich.table import Table

    if as_json:
        from jerkplan.cli.json_output import emit

        document = asdict(robot)
        document["path"] = str(robot.path)
        for joint in document["joints"]:
            for key in ("lower", "upper", "velocity", "effort"):
                if not math.isfinite(joint[key]):
                    joint[key] = None
        document["end_effector_like"] = list(robot.end_effector_like)
        emit(document)
        return
    stdout.print(Text(f"{robot.name}: {robot.robot_name} ({robot.path})"))
    stdout.print(Text(f"problem file: robot: {{{robot.entry}}}"))
    stdout.print(f"mass {robot.mass:.4g} kg in {len(robot.links)} links")
    joints = Table(title="joints (URDF limits; a problem file's unset limits take them)",
                   title_justify="left")  # fmt: skip
    for column in ("joint", "kind", "position [rad or m]", "|velocity|", "|effort|"):
        joints.add_column(column)

    def g(value: float) -> str:
        return "-" if not math.isfinite(value) else f"{value:.4g}"

    for joint in robot.joints:
        position = (
            "-" if not math.isfinite(joint.lower) else f"{g(joint.lower)} .. {g(joint.upper)}"
        )
        joints.add_row(Text(joint.name), joint.kind, position, g(joint.velocity), g(joint.effort))
    stdout.print(joints)
    for joint, value in robot.locked.items():
        stdout.print(Text(f"locked (not planned): {joint} at {value:g}"))
    stdout.print(Text("links: " + ", ".join(robot.links)))
    like = [link for link in robot.end_effector_like if link != robot.end_effector]
    hint = f"; links named like one: {', '.join(like)}" if like else ""
    stdout.print(
        Text(
            f"default end effector: {robot.end_effector} (the last link; set "
            f"robot.end_effector to choose another{hint})"
        )
    )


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
