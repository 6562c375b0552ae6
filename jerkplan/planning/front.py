"""``jerkplan solve`` for a problem with several objectives: a Pareto front, its ends and knee.

With the ``front`` preset (the default for such problems) the search is helped in three
ways, every evaluation counted: the initial population holds the baseline, the LP optimum of
the jerk objective (when one is listed) and, for each objective that is not a jerk kind,
the best of a short single-objective run (the ``default`` preset's DE, a tenth of the
budget each); after the front run, the jerk end is polished (a short SLP, `END_POLISH`,
every limit kept) and merged back. With an end-effector target (a goal or Cartesian vias)
the one-objective solve's start (`jerkplan.planning.reach.reach_start`: a motion restored to
the target) joins the initial population and the seeding runs' start, since the GA's
variation seldom lands within a target's tolerance. The ``nsga2`` preset gets none of this
(Deb et al. 2002 as published, for a like-for-like comparison) and starts from a random
population.

The GA judges its populations as a single-objective solve's GA does (limits and peak
objectives by the `Screen` rule, never below their peaks between the samples); the front it
returns is judged again exactly (peaks located, `ObjectivesFitness` by the `Peaks` rule),
and that is the front reported.

The knee is the point of the front, normalised to [0, 1] per objective, farthest from the
line through its two ends (for three objectives, the plane through its three ends):
:func:`jerkplan.ga.pareto.knee_index`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from jerkplan.bound.lp import KinematicBound, kinematic_bound
from jerkplan.bound.lp import certified as meets_every_limit
from jerkplan.ga import GASettings, pareto, run_ga
from jerkplan.ga.goals import feasible_front
from jerkplan.ga.types import GenerationRecord, SearchResult
from jerkplan.limits import Peaks
from jerkplan.local import PolishSettings, polish
from jerkplan.local.budget import Budget
from jerkplan.planning.objectives import ObjectivesFitness
from jerkplan.planning.outcome import SolveOutcome, front_outcome
from jerkplan.planning.reach import reach_start
from jerkplan.planning.solve import ObjectiveColumn, SolveOptions, effective_settings
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.baseline import baseline_knots
from jerkplan.trajectory.objectives import JERK_OBJECTIVES

SEED_SHARE = 0.1
"""Fraction of the budget each single-objective seeding run may spend (``front`` preset)."""

HELPED_PRESETS = frozenset({"front"})

END_POLISH = PolishSettings(max_iterations=15, sqp_iterations=0, max_hops=0)
"""The jerk end's polish: SLP only, 15 programmes (about 300 evaluations on the planar task,
against about 1,400 for the full polish of ``solve``, which ends within 1e-4 of it there)."""


_SEED_POPULATION = 40
"""The population of each seeding run (`_seed_run`)."""


@dataclass(frozen=True)
class _Limits:
    """The solve's ``time_limit`` and ``max_evaluations`` for each of its steps."""

    fitness: ObjectivesFitness
    deadline: float | None
    max_evaluations: int | None

    def evaluations_left(self, keep: int = 0) -> int | None:
        """Evaluations the next step may spend, ``keep`` left for the steps after it (every
        evaluation so far counted), or None."""
        if self.max_evaluations is None:
            return None
        return max(self.max_evaluations - self.fitness.evaluations - keep, 0)

    def budget(self) -> Budget:
        return Budget(deadline=self.deadline, evaluations=self.evaluations_left())

    def spent(self) -> bool:
        """Whether no step may start any more (the count reached or the deadline passed)."""
        return self.budget().spent(0)


def _seed_run(
    fitness: ObjectivesFitness,
    column: int,
    settings: GASettings,
    problem: Problem,
    limits: _Limits,
    start: FloatArray | None = None,
) -> FloatArray:
    """Best knots of a short single-objective DE run on objective ``column``, shape (D,),
    from the baseline (and ``start``, (D,), an end-effector target's, when given)."""
    budget = max(int(SEED_SHARE * settings.budget), _SEED_POPULATION)
    population = _SEED_POPULATION
    generations = max(2, 1 + (budget - population) // population)
    seed_settings = GASettings.model_validate(
        {"preset": "default", "population": population, "generations": generations}
    )
    result = run_ga(
        ObjectiveColumn(fitness, column),
        problem.search_lower,
        problem.search_upper,
        seed_settings,
        seed=settings.seed + 1 + column,
        initial=np.clip(
            np.array([baseline_knots(problem.spline), *([] if start is None else [start])]),
            problem.search_lower,
            problem.search_upper,
        ),
        deadline=limits.deadline,
        max_evaluations=limits.evaluations_left(keep=settings.population),
    )
    if result.stop_reason == "interrupted":  # run_ga keeps its best; the user asked to stop
        raise KeyboardInterrupt
    return result.best_x


def solve_front(
    problem: Problem,
    options: SolveOptions,
    on_generation: Callable[[GenerationRecord], None] | None = None,
) -> SolveOutcome:
    """Approximate the problem's Pareto front; see the module docstring for the method.

    ``options`` act as for one objective: ``time_limit`` and ``max_evaluations`` bound the
    seeding runs, the front run and the polish together (a seeding run is left out when it
    would not leave the front run its first population; that population is always judged,
    so a cap below it is exceeded by it); ``force_search`` leaves the LP optimum out of the
    seeds; ``knots`` joins the seeds. (A front's problem file has no ``ga.target`` nor
    ``ga.target_gap``: `jerkplan.problem.loader` refuses them.)
    """
    started = time.perf_counter()
    settings = effective_settings(problem, options)
    kinds = problem.objectives
    fitness = ObjectivesFitness(problem, kinds)
    limits = _Limits(
        fitness,
        None if options.time_limit is None else started + options.time_limit,
        options.max_evaluations,
    )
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
    result: SearchResult | None = None
    reach_evaluations = 0  # the restoration of an end-effector target's start
    aimed = None
    try:
        if helped and not interrupted:
            seeded.append("baseline")
            if has_jerk and bound.x is not None and not options.force_search:
                seeds.append(np.clip(bound.x, lower, upper))
                seeded.append(f"{problem.objective} (LP optimum)")
            # an end-effector target: start where it is met, the seed runs too (`reach_start`)
            if options.knots is None:
                aimed = reach_start(problem, limits.budget())
            if aimed is not None:
                reach_evaluations += aimed.evaluations
                seeds.append(aimed.x)
                seeded.append("reach-start")
            for m, kind in enumerate(kinds):
                left = limits.evaluations_left(keep=settings.population)
                if kind not in JERK_OBJECTIVES and (left is None or left >= _SEED_POPULATION):
                    start = None if aimed is None else aimed.x
                    seeds.append(_seed_run(fitness, m, settings, problem, limits, start))
                    seeded.append(kind)
        if options.knots is not None:
            if not helped:  # the warm start alone, not the baseline
                seeds, seeded = [], []
            seeds.append(np.clip(options.knots, lower, upper))
            seeded.append("knots")
        if not interrupted:
            result = run_ga(
                fitness,
                lower,
                upper,
                settings,
                seed=settings.seed,
                objectives=len(kinds),
                initial=np.array(seeds) if seeded else None,
                on_generation=on_generation,
                deadline=limits.deadline,
                max_evaluations=limits.evaluations_left(),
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
    if (
        helped
        and has_jerk
        and options.polish
        and not interrupted
        and result is not None
        and not limits.spent()
    ):
        jerk_column = kinds.index(problem.objective)
        start = X[int(np.argmin(np.where(total == 0.0, F[:, jerk_column], np.inf)))]
        try:
            refined = polish(problem, start, END_POLISH, limits.budget())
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
    # `ObjectivesFitness` by the `Peaks` rule), then its non-dominated feasible points again;
    # judging is not searching, so these evaluations are not counted
    judged = ObjectivesFitness(problem, kinds, Peaks())(X)
    F, total = judged.objectives, judged.violation.sum(axis=1)
    keep = feasible_front(F, total)
    feasible = keep.size > 0
    if not feasible:
        keep = np.array([int(np.argmin(total))], dtype=np.intp)
    X, F, total = X[keep], F[keep], total[keep]
    return front_outcome(
        kinds, X, F, total, feasible, pareto.knee_index(F) if feasible else 0,
        settings=settings, ga=result, bound=bound,
        evaluations=fitness.evaluations + polish_evaluations + reach_evaluations,
        interrupted=interrupted,
        stop_reason="interrupted" if result is None or interrupted else str(result.stop_reason),
        jerk_optimum=jerk_optimum, seeded=tuple(seeded), polished=polished,
    )  # fmt: skip
