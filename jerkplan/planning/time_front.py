"""``objective: [<jerk kind>, time]``: the smoothness-time front (docs/method.md).

The shortest motion (`jerkplan.planning.shortest_motion`, at the problem's split or the
free split it found) is the front's short end. The jerk objective is then solved at
``points`` totals from that shortest total to the largest, geometrically spaced (the jerk
falls as about T^-3, so the short end gets the closer points), the split kept, each solve a
fixed-duration problem warm-started with the previous point's motion time-scaled to the new
total (feasible there when start and goal are at rest, so every point after the first has a
feasible start). The non-dominated feasible points are the front; its knee
(`jerkplan.ga.pareto.knee_index`) is written as the trajectory.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from jerkplan.bound.lp import KinematicBound
from jerkplan.ga import GASettings, pareto
from jerkplan.ga.types import GenerationRecord
from jerkplan.planning.durations import at_durations, at_rest, judge, scale_knots
from jerkplan.planning.outcome import SolveOutcome, front_outcome
from jerkplan.planning.shortest_motion import OuterBudget, _solve
from jerkplan.planning.solve import SolveOptions, effective_settings
from jerkplan.planning.timed import ShortestMotion, SplitSearch, TimeSearch
from jerkplan.problem.free_durations import TIME_OBJECTIVE
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values


def front_totals(shortest: float, longest: float, points: int) -> list[float]:
    """The totals a front is solved at: ``points`` from ``shortest`` to ``longest``, s,
    geometrically spaced (both ends included)."""
    if longest <= shortest:
        return [shortest]
    return [float(t) for t in np.geomspace(shortest, longest, points)]


def time_front(
    problem: Problem,
    options: SolveOptions | OuterBudget,
    found: ShortestMotion,
    last: SolveOutcome,
    search: SplitSearch | None = None,
    on_generation: Callable[[GenerationRecord], None] | None = None,
) -> SolveOutcome:
    """The jerk-time front from the shortest motion ``found`` (``last``: its last solve;
    ``search``: its free split's) (module docstring), as a front's outcome whose
    ``time.problem`` is at the knee's durations."""
    free = problem.free_durations
    assert free is not None
    kinds = (problem.objective, TIME_OBJECTIVE)
    fractions = found.fractions
    budget = options if isinstance(options, OuterBudget) else OuterBudget(options)
    settings = effective_settings(problem, budget.options)
    if found.upper is None:  # nothing feasible: one least-violating point
        F = np.array([[np.inf, free.total_max]])
        jerk = float(objective_values(found.problem.spline, found.x[None, :], kinds[0])[0])
        F[0, 0] = jerk
        time = TimeSearch(found.problem, found, free.split, search, (free.total_max,))
        return _outcome(kinds, found.x[None, :], F, False, settings, last.bound, 0, time)
    totals = front_totals(found.upper, free.total_max, free.points)
    scalable = at_rest(found.problem)
    rows, values, evaluations = [found.x], [(float(found.tie_breaker or 0.0), totals[0])], 0
    bound = last.bound
    for total in totals[1:]:
        if budget.spent():  # the budget is the whole front's: the points so far are kept
            break
        at = at_durations(problem, total * fractions)
        previous_x, previous_total = rows[-1], values[-1][1]
        warm = scale_knots(at, previous_x, total / previous_total) if scalable else previous_x
        outcome, feasible = _solve(at, budget, warm, on_generation)
        evaluations += outcome.evaluations
        bound = outcome.bound  # the last, at the largest total: below every point's jerk
        if feasible:
            x = outcome.x
        elif bool(judge(at, warm[None, :])[0]):
            x = warm
        else:
            continue
        rows.append(np.asarray(x))
        values.append((float(objective_values(at.spline, x[None, :], kinds[0])[0]), total))
    interrupted = budget.interrupted is not None
    X = np.asarray(rows)
    F = np.asarray(values, dtype=np.float64)
    keep = np.nonzero(pareto.non_dominated(F))[0]
    keep = keep[np.argsort(F[keep, 0], kind="stable")]
    X, F = X[keep], F[keep]
    knee = pareto.knee_index(F) if F.shape[0] > 2 else 0
    spent = evaluations + found.evaluations
    knee_problem = at_durations(problem, F[knee, 1] * fractions)
    time = TimeSearch(knee_problem, found, free.split, search, tuple(totals))
    return _outcome(kinds, X, F, True, settings, bound, knee, time, spent, interrupted)


def _outcome(
    kinds: tuple[str, ...],
    X: FloatArray,
    F: FloatArray,
    feasible: bool,
    settings: GASettings,
    bound: KinematicBound,
    knee: int,
    time: TimeSearch,
    evaluations: int = 0,
    interrupted: bool = False,
) -> SolveOutcome:
    """The front as a solve's outcome: no front GA (``ga`` None, stop reason
    ``per-duration``), its knee as ``x``."""
    violation = np.zeros(F.shape[0]) if feasible else np.ones(F.shape[0])
    return front_outcome(
        kinds, X, F, violation, feasible, knee, settings=settings, ga=None, bound=bound,
        evaluations=evaluations, interrupted=interrupted,
        stop_reason="interrupted" if interrupted else "per-duration", time=time,
    )  # fmt: skip
