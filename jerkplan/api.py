"""The public Python API: what the commands do, for a notebook or another program.

Example::

    from jerkplan import load_problem, solve, evaluate

    problem = load_problem("configs/planar2dof.yaml")
    solution = solve(problem, seed=3)
    print(solution.status, solution.objective)     # feasible 2.50834...
    solution.write("out/planar2dof.csv")           # the CSV and result.json, as `jerkplan solve`

    paper = evaluate(problem, "configs/paper-knots.yaml")
    print(paper.status, paper.report.limits)

The command line is built on these functions, so both give the same results, byte for byte.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from jerkplan.bound.lp import KinematicBound, kinematic_bound
from jerkplan.bound.lp import certified as meets_every_limit
from jerkplan.ga.moea import FrontGenerationStats
from jerkplan.ga.types import GenerationStats
from jerkplan.output.writer import WrittenResult, write_trajectory
from jerkplan.planning.front import FrontOutcome
from jerkplan.planning.front import solve_front as _solve_front
from jerkplan.planning.report import TrajectoryReport, build_report
from jerkplan.planning.solve import (
    SolveOptions,
    SolveOutcome,
    ga_summary,
    solve_extra,
    solve_problem,
)
from jerkplan.problem.knots_file import load_knots
from jerkplan.problem.loader import load_problem as _load_problem
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.problem.overrides import parse_overrides

__all__ = ["Solution", "evaluate", "load_problem", "lower_bound", "solve", "solve_front"]


def load_problem(path: str | Path, overrides: Sequence[str] = ()) -> Problem:
    """Read, validate and resolve a problem file (raises `jerkplan.errors.InputError`).

    ``overrides`` are ``PATH=VALUE`` edits of the file's data, as ``--set`` takes them
    (``"task.knots=3"``, ``"limits.tau=[2, 2.5]"``); result.json records them.
    """
    return _load_problem(Path(path), parse_overrides(overrides))


@dataclass(frozen=True)
class Solution:
    """A judged trajectory of one problem, from `solve` or `evaluate`.

    Attributes:
        problem: the problem.
        x: the knots, shape (D,).
        command: ``solve`` or ``evaluate``.
        outcome: what the solve did (bound, GA, polish), or None for ``evaluate``.
        bound: the kinematic lower bound, when computed.
        started: ``time.perf_counter()`` when the work began (for ``wall_time_s``).
    """

    problem: Problem
    x: FloatArray
    command: str
    outcome: SolveOutcome | None = None
    bound: KinematicBound | None = None
    started: float = field(default_factory=time.perf_counter)

    @cached_property
    def report(self) -> TrajectoryReport:
        """Samples, dynamics, margins and exact extremes of ``x``."""
        return build_report(self.problem, self.x)

    @property
    def interrupted(self) -> bool:
        return self.outcome is not None and self.outcome.interrupted

    @property
    def certified(self) -> bool:
        """``x`` is the LP optimum and meets every limit: the global optimum."""
        if self.outcome is not None:
            return self.outcome.certified
        return self.bound is not None and meets_every_limit(self.problem, self.bound)

    @property
    def status(self) -> str:
        """``feasible``, ``infeasible`` or ``interrupted``, as in result.json."""
        if self.interrupted:
            return "interrupted"
        return "feasible" if self.report.feasible else "infeasible"

    @property
    def objective(self) -> float:
        """The exact objective of ``x``, in the objective's unit."""
        return self.report.objective

    def write(self, csv_path: str | Path) -> WrittenResult:
        """Write the trajectory CSV at ``csv_path`` and result.json beside it, atomically."""
        outcome = self.outcome
        lower_bound = self.bound.value if self.bound is not None else None
        return write_trajectory(
            self.problem,
            self.x,
            Path(csv_path),
            command=self.command,
            started=self.started,
            interrupted=self.interrupted,
            ga=ga_summary(outcome) if outcome is not None else None,
            lower_bound=lower_bound,
            certified=self.certified,
            extra=solve_extra(outcome, self.problem) if outcome is not None else None,
            report=self.report,
        )


def solve(
    problem: Problem,
    *,
    seed: int | None = None,
    generations: int | None = None,
    population: int | None = None,
    polish: bool = True,
    force_search: bool = False,
    time_limit: float | None = None,
    max_evaluations: int | None = None,
    knots: str | Path | None = None,
    on_generation: Callable[[GenerationStats], None] | None = None,
) -> Solution:
    """Bound, search, polish and certify, as ``jerkplan solve``; None keeps the file's value.

    ``time_limit`` (seconds) and ``max_evaluations`` stop the solve early (see
    `SolveOptions`); ``knots``, a knots file (as for `evaluate`, or a result.json),
    warm-starts it (`SolveOptions.knots` takes an array).
    """
    started = time.perf_counter()
    warm = None if knots is None else load_knots(Path(knots), problem)
    options = SolveOptions(
        seed=seed,
        generations=generations,
        population=population,
        polish=polish,
        force_search=force_search,
        time_limit=time_limit,
        max_evaluations=max_evaluations,
        knots=warm,
    )
    outcome = solve_problem(problem, options, on_generation)
    return Solution(problem, outcome.x, "solve", outcome, outcome.bound, started)


def solve_front(
    problem: Problem,
    *,
    seed: int | None = None,
    generations: int | None = None,
    population: int | None = None,
    polish: bool = True,
    on_generation: Callable[[FrontGenerationStats], None] | None = None,
) -> FrontOutcome:
    """The Pareto front of a problem with several objectives, as ``jerkplan solve`` finds it.

    Write it with `jerkplan.output.front.write_front` (the front CSV and the knee's result).
    """
    options = SolveOptions(seed=seed, generations=generations, population=population, polish=polish)
    return _solve_front(problem, options, on_generation)


def evaluate(problem: Problem, knots: FloatArray | str | Path) -> Solution:
    """Judge a knot set, as ``jerkplan evaluate``: an array of shape (D,) or a knots file."""
    started = time.perf_counter()
    if isinstance(knots, str | Path):
        x = load_knots(Path(knots), problem)
    else:
        x = np.asarray(knots, dtype=np.float64)
        if x.shape != (problem.spline.dimension,):
            raise ValueError(f"knots of shape {x.shape}, expected ({problem.spline.dimension},)")
    return Solution(problem, x, "evaluate", started=started)


def lower_bound(problem: Problem) -> KinematicBound:
    """The certified kinematic lower bound, as ``jerkplan bound``."""
    return kinematic_bound(problem)
