"""The outer search over durations for an end-effector goal (`jerkplan.planning.shortest_motion`).

The kinematic programme relaxes an end-effector goal (its final positions anywhere in the
search box), so staying still meets it at every total: its bisection on the total
(`jerkplan.bound.shortest.shortest_duration`) would only halve the total towards zero and
excludes no total. `relaxed_bracket` says so directly: a lower bound of 0 (trivially valid)
and no knots, so that the search starts with a solve at the largest total, from the reach
start (`jerkplan.planning.reach`), and time-scales the answer down (scaling keeps the path,
so the end pose and the final positions).
"""

from __future__ import annotations

import numpy as np

from jerkplan.bound.shortest import ShortestDuration
from jerkplan.planning.durations import at_rest
from jerkplan.planning.pinned_durations import DurationMap
from jerkplan.planning.timed import Unbracketed
from jerkplan.problem.model import FloatArray, Problem


def relaxed_bracket(problem: Problem, fractions: FloatArray, smallest: float) -> ShortestDuration:
    """The kinematic bracket of ``problem`` (an end-effector goal) at split ``fractions``
    (m+1,): lower 0, upper ``smallest`` (s, the smallest total allowed), no knots and no
    programme solved; certified when time scaling applies (`at_rest`)."""
    return ShortestDuration(
        lower=0.0,
        upper=float(smallest),
        fractions=np.asarray(fractions, dtype=np.float64),
        x=None,
        certified=at_rest(problem),
        programmes=0,
    )


def unbracketed(goal_pose: bool, durations: DurationMap) -> Unbracketed:
    """Why a search has no bracket (an end-effector goal or vias pinning knot times) and,
    with vias, the durations' map (the pinned segments' ``offset`` and ``slope``)."""
    why = []
    if goal_pose:
        why.append("the programme relaxes the end-effector goal (staying still meets it)")
    if durations.pinned:
        why.append("vias pin their knots' times, so the segments do not scale with the total")
    if not durations.pinned:
        return Unbracketed(reasons=tuple(why))
    return Unbracketed(
        reasons=tuple(why),
        offset=durations.offset,
        slope=durations.slope,
        smallest=durations.smallest,
    )
