"""``jerkplan solve`` for a problem with several objectives: a Pareto front, its ends and knee.

With the ``front`` preset (the default for such problems) the search is helped in three
ways, every evaluation counted: the initial population holds the baseline, the LP optimum of
the jerk objective (when one is listed) and, for each objective that is not a jerk kind,
the best of a short single-objective run (the ``default`` preset's DE, a tenth of the
budget each); after the front run, the jerk end is polished (a short SLP, `END_POLISH`,
every limit kept) and merged back. The ``nsga2`` preset gets none of this (Deb et al. 2002
as published, for a like-for-like comparison) and starts from a random population.

The GA judges its populations as a single-objective solve's GA does (limits and peak
objectives at ``screen`` resolution, never below their peaks between the samples); the
front it returns is judged again exactly (peaks located, `ObjectivesFitness` at ``exact``),
and that is the front reported.

The knee is the point of the front, normalised to [0, 1] per objective, farthest from the
line through its two ends (for three objectives, the plane through its three ends):
:func:`jerkplan.ga.pareto.knee_index`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from jerkplan.bound.lp import KinematicBound, kinematic_bound
from jerkplan.bound.lp import certified as meets_every_limit
from jerkplan.ga import GASettings, pareto, run_ga
from jerkplan.ga.moea import FrontGenerationStats, FrontResult, feasible_front, run_front_ga
from jerkplan.ga.types import Evaluation
from jerkplan.local import PolishSettings, polish
from jerkplan.planning.objectives import ObjectivesFitness
from jerkplan.planning.solve import SolveOptions, effective_settings
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.problem.schema import JERK_OBJECTIVES
from jerkplan.trajectory.baseline import baseline_knots

SEED_SHARE = 0.1
"""Fraction of the budget each single-objective seeding run may spend (``front`` preset)."""

HELPED_PRESETS = frozenset({"front"})

END_POLISH = PolishSettings(max_iterations=15, sqp_iterations=0, max_hops=0)
"""The jerk end's polish: SLP only, 15 programmes (about 300 evaluations on the planar task,
against about 1,400 for the full polish of ``solve``, which ends within 1e-4 of it there)."""


@dataclass(frozen=True)
class FrontOutcome:
    """What a front solve found.

    Attributes:
        kinds: the objectives, (M,). x: the front's knots, shape (F, D), sorted by the first
            objective. objectives: shape (F, M). violation: total normalised, shape (F,)
            (all 0 when ``feasible``). feasible: the front is of feasible points; when
            False it is one least-violating point. knee: row of the knee in ``x``.
        hypervolume: of the front against ``reference`` (M,): `summary_reference`.
        bound: the jerk objective's kinematic LP (its value bounds any front's jerk end).
        jerk_optimum: the single-objective jerk optimum when the LP certified it, else None.
        ga: the front run, or None when interrupted before its first population.
        evaluations: every evaluation: seeding, front run and polish.
    """

    kinds: tuple[str, ...]
    x: FloatArray
    objectives: FloatArray
    violation: FloatArray
    feasible: bool
    knee: int
    hypervolume: float
    reference: FloatArray
    settings: GASettings
    bound: KinematicBound
    jerk_optimum: float | None
    ga: FrontResult | None
    interrupted: bool
    evaluations: int
    seeded: tuple[str, ...]
    polished: bool

    def ends(self) -> dict[str, int]:
        """Row of the point best in each objective, by kind."""
        return {kind: int(np.argmin(self.objectives[:, m])) for m, kind in enumerate(self.kinds)}


class _Column:
    """One objective of an `ObjectivesFitness` as a single-objective GA fitness."""

    def __init__(self, fitness: ObjectivesFitness, column: int) -> None:
        self.fitness = fitness
        self.column = column

    def __call__(self, X: FloatArray) -> Evaluation:
        ev = self.fitness(X)
        return Evaluation(objective=ev.objectives[:, self.column], violation=ev.violation)


def _seed_run(
    fitness: ObjectivesFitness, column: int, settings: GASettings, problem: Problem
) -> FloatArray:
    """Best knots of a short single-objective DE run on objective ``column``, shape (D,)."""
    budget = max(int(SEED_SHARE * settings.budget), 40)
    population = 40
    generations = max(2, 1 + (budget - population) // population)
    seed_settings = GASettings.model_validate(
        {"preset": "default", "population": population, "generations": generations}
    )
    result = run_ga(
        _Column(fitness, column),
        problem.search_lower,
        problem.search_upper,
        seed_settings,
        seed=settings.seed + 1 + column,
        initial=np.clip(baseline_knots(problem.spline), problem.search_lower, problem.search_upper)[
            None, :
        ],
    )
    if result.stop_reason == "interrupted":  # run_ga keeps its best; the user asked to stop
        raise KeyboardInterrupt
    return result.best_x


def summary_reference(objectives: FloatArray) -> FloatArray:
    """The reference point of a front's summary hypervolume, shape (M,): per objective, the
    front's nadir plus 10 % of its range (plus 1e-9 of the nadir's size, so that a front of
    one point, or one flat in an objective, still has a positive hypervolume)."""
    nadir = objectives.max(axis=0)
    span = np.ptp(objectives, axis=0)
    return np.asarray(nadir + 0.1 * span + 1e-9 * (1.0 + np.abs(nadir)))


def solve_front(
    problem: Problem,
    options: SolveOptions,
    on_generation: Callable[[FrontGenerationStats], None] | None = None,
) -> FrontOutcome:
    """Approximate the problem's Pareto front; see the module docstring for the method."""
    settings = effective_settings(problem, options)
    kinds = problem.objectives
    fitness = ObjectivesFitness(problem, kinds)
    lower, upper = problem.search_lower, problem.search_upper
    helped = settings.preset in HELPED_PRESETS
    has_jerk = any(k in JERK_OBJECTIVES for k in kinds)
    interrupted = False
    try:
        bound = (
            kinematic_bound(problem)
            if has_jerk
            else KinematicBound("unsupported", None, None, "no jerk objective")
        )
    except KeyboardInterrupt:
        bound = KinematicBound("unsupported", None, None, "interrupted before it was solved")
        interrupted = True
    jerk_optimum = (
        bound.value
        if has_jerk and bound.x is not None and meets_every_limit(problem, bound)
        else None
    )
    seeds: list[FloatArray] = [np.clip(baseline_knots(problem.spline), lower, upper)]
    seeded: list[str] = []
    result: FrontResult | None = None
    try:
        if helped and not interrupted:
            seeded.append("baseline")
            if has_jerk and bound.x is not None:
                seeds.append(np.clip(bound.x, lower, upper))
                seeded.append(f"{problem.objective} (LP optimum)")
            for m, kind in enumerate(kinds):
                if kind not in JERK_OBJECTIVES:
                    seeds.append(_seed_run(fitness, m, settings, problem))
                    seeded.append(kind)
        if not interrupted:
            result = run_front_ga(
                fitness,
                lower,
                upper,
                settings,
                seed=settings.seed,
                initial=np.array(seeds) if helped else None,
                on_generation=on_generation,
            )
    except KeyboardInterrupt:
        interrupted = True
    if result is None:  # stopped before the front run judged its first population
        X = np.array(seeds)
        ev = fitness(X)
        F, total = ev.objectives, ev.violation.sum(axis=1)
    else:
        interrupted = result.stop_reason == "interrupted"
        X, F, total = result.x, result.objectives, result.violation.sum(axis=1)
    polished = False
    polish_evaluations = 0
    if helped and has_jerk and options.polish and not interrupted and result is not None:
        jerk_column = kinds.index(problem.objective)
        start = X[int(np.argmin(np.where(total == 0.0, F[:, jerk_column], np.inf)))]
        try:
            refined = polish(problem, start, END_POLISH)
        except KeyboardInterrupt:
            interrupted = True
        else:
            polish_evaluations = refined.evaluations
            if refined.objective_after < refined.objective_before:
                ev = fitness(refined.x[None, :])
                X = np.vstack([X, refined.x[None, :]])
                F = np.vstack([F, ev.objectives])
                total = np.r_[total, ev.violation.sum(axis=1)]
                polished = True
    # the front as reported: every point judged exactly (peaks located between the samples,
    # `ObjectivesFitness` at resolution exact), then its non-dominated feasible points again;
    # judging is not searching, so these evaluations are not counted
    judged = ObjectivesFitness(problem, kinds, resolution="exact")(X)
    F, total = judged.objectives, judged.violation.sum(axis=1)
    keep = feasible_front(F, total)
    feasible = keep.size > 0
    if not feasible:
        keep = np.array([int(np.argmin(total))], dtype=np.intp)
    X, F, total = X[keep], F[keep], total[keep]
    reference = summary_reference(F)
    return FrontOutcome(
        kinds=kinds,
        x=X,
        objectives=F,
        violation=total,
        feasible=feasible,
        knee=pareto.knee_index(F) if feasible else 0,
        hypervolume=pareto.hypervolume(F, reference) if feasible else 0.0,
        reference=reference,
        settings=settings,
        bound=bound,
        jerk_optimum=jerk_optimum,
        ga=result,
        interrupted=interrupted,
        evaluations=fitness.evaluations + polish_evaluations,
        seeded=tuple(seeded),
        polished=polished,
    )
