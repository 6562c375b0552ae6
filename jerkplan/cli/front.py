"""``jerkplan solve`` on a problem with several objectives: progress, tables, files, exit."""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from rich.markup import escape
from rich.table import Table

from jerkplan.cli.console import generation_bar, stdout
from jerkplan.cli.describe import result_table
from jerkplan.errors import ExitCode, InfeasibleProblemError, RunInterruptedError

if TYPE_CHECKING:
    from jerkplan.cli.signals import Interrupts
    from jerkplan.ga.moea import FrontGenerationStats
    from jerkplan.output.result_data import ResultData
    from jerkplan.planning.front import FrontOutcome
    from jerkplan.problem.model import Problem


def _progress(
    quiet: bool, total: int
) -> tuple[Callable[[FrontGenerationStats], None] | None, Callable[[], None]]:
    """The front's progress bar: its size and hypervolume."""

    def show(stats: FrontGenerationStats) -> dict[str, str]:
        return {"size": str(stats.front_size), "hv": f"{stats.hypervolume:.4g}"}

    fields = "front {task.fields[size]} points, hypervolume {task.fields[hv]}"
    return generation_bar(quiet, total, fields, show)


def _g(value: float) -> str:
    return f"{value:.4g}" if math.isfinite(value) else "-"


def front_table(problem: Problem, outcome: FrontOutcome) -> Table:
    """The front's summary: objectives, size, ends, knee, hypervolume, search."""
    from jerkplan.planning.objectives import UNITS

    table = Table(title="front", show_header=False, title_justify="left")
    table.add_column("key", style="bold")
    table.add_column("value")
    kinds = outcome.kinds
    table.add_row("objectives", escape(", ".join(f"{k} [{UNITS[k]}]" for k in kinds)))
    table.add_row(
        "points",
        f"{outcome.x.shape[0]} "
        + ("feasible" if outcome.feasible else "(none feasible: the least-violating point)"),
    )

    def values(row: int) -> str:
        return ", ".join(_g(float(v)) for v in outcome.objectives[row])

    for kind, row in outcome.ends().items():
        table.add_row(f"end {kind}", f"point {row}: ({values(row)})")
    table.add_row("knee", f"point {outcome.knee}: ({values(outcome.knee)})")
    reference = ", ".join(_g(float(v)) for v in outcome.reference)
    table.add_row("hypervolume", f"{outcome.hypervolume:.6g} (reference {reference})")
    if outcome.bound.value is not None:
        table.add_row(f"{problem.objective} lower bound", _g(outcome.bound.value))
    if outcome.jerk_optimum is not None:
        table.add_row(f"{problem.objective} optimum", f"{_g(outcome.jerk_optimum)} (LP-certified)")
    ga = outcome.ga
    reasons = {"generations": "generation limit", "stall": "hypervolume stalled"}
    stop = (
        "interrupted"
        if ga is None
        else f"{ga.generations_run} generations ({reasons.get(ga.stop_reason, ga.stop_reason)})"
    )
    table.add_row("search", f"{outcome.settings.preset}, {stop}, {outcome.evaluations} evaluations")
    if outcome.seeded:
        table.add_row("seeded with", escape(", ".join(outcome.seeded)))
    return table


def solve_front_command(
    problem: Problem,
    output: Path,
    *,
    seed: int | None,
    generations: int | None,
    population: int | None,
    polish: bool,
    quiet: bool,
    plots: bool,
    draw_plots: Callable[[ResultData], None],
    interrupts: Interrupts,
    as_json: bool = False,
) -> None:
    """Solve for the front, write it and its knee, print the tables, raise the exit's error.

    ``as_json``: no progress, tables or "wrote" lines; one JSON document on stdout instead
    (the knee's summary as for any solve, with ``front``: the front block of result.json
    without its history, and ``files.front``).
    """
    from jerkplan.api import solve_front
    from jerkplan.output.front import write_front
    from jerkplan.output.front_figures import draw_front_figure, draw_front_motion
    from jerkplan.planning.solve import SolveOptions, effective_settings

    started = time.perf_counter()
    with interrupts.raising():
        options = SolveOptions(seed=seed, generations=generations, population=population)
        generations_total = effective_settings(problem, options).generations
        on_generation, stop = _progress(quiet or as_json, generations_total)
        try:
            outcome = solve_front(
                problem,
                seed=seed,
                generations=generations,
                population=population,
                polish=polish,
                on_generation=on_generation,
            )
        finally:
            stop()
    written = write_front(problem, outcome, output, started=started)
    trajectory = written.trajectory
    if not (quiet or as_json):
        stdout.print(front_table(problem, outcome))
        stdout.print(
            result_table(
                problem,
                trajectory.report,
                f"{trajectory.summary.status} (the knee, point {outcome.knee})",
                lower_bound=outcome.bound.value,
            )
        )
    if not as_json:
        stdout.print(
            f"wrote {escape(str(written.front_csv))}, {escape(str(trajectory.csv_path))} and "
            f"{escape(str(trajectory.json_path))}"
        )
    stopped = outcome.interrupted or interrupts.interrupted
    figures: list[str] = []
    if plots and not stopped:
        with stdout.capture() if as_json else contextlib.nullcontext() as captured:
            for picture in (
                draw_front_figure(problem, outcome, output),
                draw_front_motion(problem, outcome, output),
            ):
                if picture is not None:
                    stdout.print(f"wrote {escape(str(picture))}")
            draw_plots(trajectory.result)
        if captured is not None:
            lines = captured.get().splitlines()
            figures = [line.removeprefix("wrote ") for line in lines if line.startswith("wrote ")]
    if as_json:
        from jerkplan.cli.json_output import emit, result_document

        code = (
            ExitCode.INTERRUPTED
            if stopped
            else (ExitCode.OK if outcome.feasible else ExitCode.INFEASIBLE)
        )
        document = result_document(trajectory, int(code), figures)
        front = dict(trajectory.summary.front or {})
        front.pop("history", None)
        document["front"] = front
        document["files"]["front"] = str(written.front_csv)
        emit(document)
    if stopped:
        raise RunInterruptedError("the front so far and its knee are written, marked interrupted")
    if not outcome.feasible:
        raise InfeasibleProblemError(
            "no trajectory met every limit; the least-violating one is written as the front"
        )
