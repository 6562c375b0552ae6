"""``solve`` of a problem with the ``time`` objective: the shortest motion (``objective:
time``) or the jerk-time front (``objective: [<jerk kind>, time]``), and the result.json keys
they add (``time``; ``objective`` is ``time`` with the shortest total as its value, and
``lower_bound`` the certified kinematic one when there is one).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from jerkplan.ga.types import GenerationRecord
from jerkplan.planning.shortest_motion import OuterBudget, ShortestMotion, shortest_motion
from jerkplan.planning.solve import SolveOptions
from jerkplan.planning.time_front import time_front
from jerkplan.planning.timed import TimedResult
from jerkplan.problem.free_durations import TIME_OBJECTIVE
from jerkplan.problem.model import Problem


def shortest(
    problem: Problem,
    options: SolveOptions | OuterBudget,
    on_generation: Callable[[GenerationRecord], None] | None = None,
) -> tuple[ShortestMotion, dict[str, Any]]:
    """The shortest motion at the problem's split (a free split searched) and its ``time``
    block."""
    free = problem.free_durations
    assert free is not None
    if free.split == "free":
        from jerkplan.planning.split_search import free_split

        found, search = free_split(problem, free, options, on_generation)
        return found, {**found.block("free"), "split_search": search}
    found = shortest_motion(problem, free, free.fractions, options, on_generation)
    return found, found.block(free.split)


def _objective_keys(found: ShortestMotion, split: str) -> dict[str, Any]:
    """``objective``, ``lower_bound``, ``gap`` and ``certified`` of a time result (a lower
    bound only where it bounds every motion: certified, at a split that is not searched)."""
    upper = found.upper
    bounds = found.lower_certified and found.lower > 0.0 and split != "free"
    lower = found.lower if bounds else None
    gap = None if upper is None or lower is None else (upper - lower) / lower
    value = upper if upper is not None else found.problem.spline.durations.sum()
    return {
        "objective": {"kind": TIME_OBJECTIVE, "value": float(value)},
        "lower_bound": lower,
        "gap": gap,
        "certified": False,
    }


def solve_time(
    problem: Problem,
    options: SolveOptions,
    on_generation: Callable[[GenerationRecord], None] | None = None,
) -> TimedResult:
    """Solve a problem whose objectives include ``time`` (module docstring)."""
    budget = OuterBudget(options)  # one budget for the whole outer search
    found, block = shortest(problem, budget, on_generation)
    if problem.has_front:
        return time_front(problem, budget, found, block, on_generation)
    extra = {"time": block, **_objective_keys(found, block["split"])}
    assert found.outcome is not None  # the tie-breaker's, or the solve at the largest total
    return TimedResult(found.problem, found.x, found.outcome, extra, found)
