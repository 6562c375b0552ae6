"""``solve`` of a problem with the ``time`` objective: the shortest motion (``objective:
time``) or the jerk-time front (``objective: [<jerk kind>, time]``), as a `SolveOutcome`
whose ``time`` (`jerkplan.planning.timed.TimeSearch`) records the outer search (result.json's
``time`` block; ``objective`` is then ``time`` with the shortest total as its value, and
``lower_bound`` the certified kinematic one when there is one).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from jerkplan.ga.types import GenerationRecord
from jerkplan.planning.outcome import SolveOutcome
from jerkplan.planning.shortest_motion import OuterBudget, shortest_motion
from jerkplan.planning.solve import SolveOptions
from jerkplan.planning.time_front import time_front
from jerkplan.planning.timed import ShortestMotion, SplitSearch, TimeSearch
from jerkplan.problem.model import Problem


def shortest(
    problem: Problem,
    options: SolveOptions | OuterBudget,
    on_generation: Callable[[GenerationRecord], None] | None = None,
) -> tuple[ShortestMotion, SolveOutcome, SplitSearch | None]:
    """The shortest motion at the problem's split (a free split searched), its last solve
    (`shortest_motion`) and the split's search (None unless ``split: free``)."""
    free = problem.free_durations
    assert free is not None
    if free.split == "free":
        from jerkplan.planning.split_search import free_split

        return free_split(problem, free, options, on_generation)
    found, outcome = shortest_motion(problem, free, free.fractions, options, on_generation)
    return found, outcome, None


def solve_time(
    problem: Problem,
    options: SolveOptions,
    on_generation: Callable[[GenerationRecord], None] | None = None,
) -> SolveOutcome:
    """Solve a problem whose objectives include ``time`` (module docstring): the outcome of
    the last solve at the written durations (the tie-breaker), or for a front the front with
    its knee as ``x``; ``x`` is the shortest motion (the tie-breaker's answer when it meets
    every limit) and ``outcome.time.problem`` the problem at its durations."""
    budget = OuterBudget(options)  # one budget for the whole outer search
    found, outcome, search = shortest(problem, budget, on_generation)
    if problem.has_front:
        return time_front(problem, budget, found, outcome, search, on_generation)
    assert problem.free_durations is not None
    time = TimeSearch(found.problem, found, problem.free_durations.split, search)
    return replace(outcome, x=found.x, time=time)  # the shortest motion, tie-broken
