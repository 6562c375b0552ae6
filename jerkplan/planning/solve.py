"""``jerkplan solve``: bound, search, polish, certify — without any terminal."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from jerkplan.bound.lp import KinematicBound, kinematic_bound
from jerkplan.bound.lp import certified as meets_every_limit
from jerkplan.ga import GAResult, GASettings, GenerationStats, run_ga
from jerkplan.local import PolishResult, polish
from jerkplan.planning.fitness import ProblemFitness
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.baseline import baseline_knots


@dataclass(frozen=True)
class SolveOptions:
    """Command-line overrides of the problem file; None keeps the file's value."""

    seed: int | None = None
    generations: int | None = None
    population: int | None = None
    polish: bool = True
    force_search: bool = False
    """Run the GA even when the LP optimum already meets every limit (it is then the answer)."""


@dataclass(frozen=True)
class SolveOutcome:
    """What a solve found.

    Attributes:
        x: the chosen decision vector, shape (D,).
        settings: the GA settings actually used (overrides applied).
        ga: the GA run, or None when none was needed: the kinematic problem was proved
            infeasible, or the LP optimum meets every limit (``certified``, unless
            ``force_search``).
        bound: the kinematic LP relaxation.
        polished: the polish step, or None when skipped.
        certified: ``x`` is the LP optimum and meets every limit: the global optimum.
        interrupted: the user stopped the run; ``x`` is the best found so far.
        source: which step produced ``x`` (``ga``, ``polish``, ``lower-bound``, ``baseline``).
    """

    x: FloatArray
    settings: GASettings
    ga: GAResult | None
    bound: KinematicBound
    polished: PolishResult | None
    certified: bool
    interrupted: bool
    source: str
    evaluations: int

    @property
    def kinematically_infeasible(self) -> bool:
        return self.bound.status == "infeasible"


def effective_settings(problem: Problem, options: SolveOptions) -> GASettings:
    """The problem's GA settings with the command-line overrides applied and re-validated."""
    overrides = {
        key: value
        for key, value in (
            ("seed", options.seed),
            ("generations", options.generations),
            ("population", options.population),
        )
        if value is not None
    }
    if not overrides:
        return problem.ga
    return GASettings.model_validate({**problem.ga.resolved(), **overrides})


def solve_problem(
    problem: Problem,
    options: SolveOptions,
    on_generation: Callable[[GenerationStats], None] | None = None,
) -> SolveOutcome:
    """Bound the problem; unless its LP optimum meets every limit, run the GA and polish it."""
    settings = effective_settings(problem, options)
    fitness = ProblemFitness(problem)
    baseline = baseline_knots(problem.spline)

    def baseline_outcome(bound: KinematicBound, interrupted: bool) -> SolveOutcome:
        """No search result to give: the baseline, the best there is before the GA."""
        return SolveOutcome(
            x=np.clip(baseline, problem.search_lower, problem.search_upper),
            settings=settings,
            ga=None,
            bound=bound,
            polished=None,
            certified=False,
            interrupted=interrupted,
            source="baseline",
            evaluations=fitness.evaluations,
        )

    try:
        bound = kinematic_bound(problem)
    except KeyboardInterrupt:
        unsolved = KinematicBound("unsupported", None, None, "interrupted before it was solved")
        return baseline_outcome(unsolved, interrupted=True)
    if bound.status == "infeasible":
        return baseline_outcome(bound, interrupted=False)
    # The LP optimum is below every feasible trajectory; if it is feasible itself, it is the
    # global optimum and nothing can beat it: no search needed.
    certified = meets_every_limit(problem, bound)
    if certified and bound.x is not None and not options.force_search:
        return SolveOutcome(
            x=bound.x,
            settings=settings,
            ga=None,
            bound=bound,
            polished=None,
            certified=True,
            interrupted=False,
            source="lower-bound",
            evaluations=fitness.evaluations + 1,
        )
    try:
        result = run_ga(
            fitness,
            problem.search_lower,
            problem.search_upper,
            settings,
            seed=settings.seed,
            initial=baseline[None, :],
            on_generation=on_generation,
        )
    except KeyboardInterrupt:  # before the first population was judged: nothing better yet
        return baseline_outcome(bound, interrupted=True)
    x, source = result.best_x, "ga"
    interrupted = result.stop_reason == "interrupted"
    polished = None
    if options.polish and not interrupted:
        try:
            polished = polish(problem, x)
        except KeyboardInterrupt:
            interrupted = True
        else:
            if polished.objective_after < polished.objective_before:
                x, source = polished.x, "polish"
    certified = certified and not interrupted
    if certified and bound.x is not None:
        x, source = bound.x, "lower-bound"
    return SolveOutcome(
        x=x,
        settings=settings,
        ga=result,
        bound=bound,
        polished=polished,
        certified=certified,
        interrupted=interrupted,
        source=source,
        evaluations=fitness.evaluations,
    )


def _finite_list(values: FloatArray) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in values]


def _not_run_reason(outcome: SolveOutcome) -> str:
    if outcome.certified:
        return "certified"
    if outcome.kinematically_infeasible:
        return "kinematically-infeasible"
    return "interrupted"


def ga_summary(outcome: SolveOutcome) -> dict[str, Any]:
    """The ``ga`` block of result.json; with the seed and settings also when the GA did not run.

    A GA that was not needed has ``generations_run`` 0, empty histories and ``stop_reason``
    ``certified`` (the LP optimum meets every limit), ``kinematically-infeasible`` or
    ``interrupted`` (before its first population was judged).
    """
    result = outcome.ga
    settings = outcome.settings
    if result is None:
        return {
            "seed": settings.seed,
            "preset": settings.preset,
            "population": settings.population,
            "generations": settings.generations,
            "generations_run": 0,
            "evaluations": 0,
            "stop_reason": _not_run_reason(outcome),
            "best_objective": None,
            "feasible": None,
            "settings": settings.resolved(),
            "history": {"best": [], "mean": [], "best_violation": [], "feasible_fraction": []},
        }
    history = result.history
    return {
        "seed": result.seed,
        "preset": settings.preset,
        "population": settings.population,
        "generations": settings.generations,
        "generations_run": result.generations_run,
        "evaluations": result.evaluations,
        "stop_reason": result.stop_reason,
        "best_objective": result.best_objective,
        "feasible": result.feasible,
        "settings": settings.resolved(),
        "history": {
            "best": _finite_list(history.best_objective),
            "mean": _finite_list(history.mean_objective),
            "best_violation": _finite_list(history.best_violation),
            "feasible_fraction": _finite_list(history.feasible_fraction),
        },
    }


def solve_extra(outcome: SolveOutcome) -> dict[str, Any]:
    """Further result.json keys: the bound's details, the polish, where ``x`` came from."""
    bound = outcome.bound
    polished = outcome.polished
    return {
        "bound": {
            "status": bound.status,
            "value": bound.value,
            "message": bound.message,
            "binding_family": bound.binding_family,
        },
        "polish": None
        if polished is None
        else {
            "objective_before": polished.objective_before,
            "objective_after": polished.objective_after,
            "iterations": polished.iterations,
            "accepted": polished.accepted,
            "stop": polished.stop,
            "hops": polished.hops,
            "evaluations": polished.evaluations,
            "message": polished.message,
        },
        "source": outcome.source,
        "evaluations": outcome.evaluations,
    }
