"""What an infeasible answer would need: the limits it breaks and a duration that meets them.

A solve that ends infeasible with the kinematic limits feasible was stopped by a dynamic
limit (torque, base force, moment, attitude) within its budget: such a limit is reported
"not met within budget", never "cannot be met" (the search is no proof). When the start and
goal are at rest and every broken limit falls as time stretches (velocity, acceleration,
jerk, torque, base force and moment; not position or base attitude, which the path fixes),
the written motion scaled in time (`jerkplan.planning.durations`) meets them from some
factor s >= 1 on: `dynamic_diagnosis` bisects s by the exact judgement (at most
`MAX_JUDGEMENTS` judgements of one trajectory), giving a total at which a motion of this
very path meets every limit.
"""

from __future__ import annotations

import numpy as np

from jerkplan.limits import FEASIBILITY_TOLERANCE, JudgementCache
from jerkplan.planning.durations import at_rest, scaled_feasible
from jerkplan.planning.infeasible import DynamicDiagnosis, TimeScaling
from jerkplan.planning.solve import infeasibility
from jerkplan.problem.model import FloatArray, Problem

SCALING_KINDS = frozenset({"v", "a", "jerk", "tau", "base_force", "base_moment"})
"""Limit kinds whose quantity falls when time is stretched along the same path."""

MAX_JUDGEMENTS = 40
LARGEST_SCALE = 2.0**10


def dynamic_diagnosis(
    problem: Problem, x: FloatArray, cache: JudgementCache | None = None
) -> DynamicDiagnosis:
    """The diagnosis of an infeasible answer ``x`` (shape (D,)) of ``problem`` (module
    docstring)."""
    kinds = tuple(entry.kind for entry in infeasibility(problem, x, cache))
    if not kinds:
        return DynamicDiagnosis(kinds, None)
    if not at_rest(problem) or not set(kinds) <= SCALING_KINDS:
        why = (
            "the start or goal moves"
            if not at_rest(problem)
            else "a broken limit does not fall with time (position or base attitude)"
        )
        return DynamicDiagnosis(kinds, TimeScaling(None, why))
    durations = problem.spline.durations
    judged = 0

    def feasible(s: float) -> bool:
        nonlocal judged
        judged += 1
        return scaled_feasible(problem, x, s)

    lower, upper = 1.0, 2.0
    while not feasible(upper):
        lower, upper = upper, 2.0 * upper
        if upper > LARGEST_SCALE or judged >= MAX_JUDGEMENTS:
            return DynamicDiagnosis(kinds, TimeScaling(None, "not met up to 1024 times"))
    while upper - lower > 1e-4 * upper and judged < MAX_JUDGEMENTS:
        middle = 0.5 * (lower + upper)
        if feasible(middle):
            upper = middle
        else:
            lower = middle
    scaling = TimeScaling(
        total=float(upper * np.sum(durations)),
        scale=float(upper),
        infeasible_scale=float(lower),
        judgements=judged,
        tolerance=FEASIBILITY_TOLERANCE,
    )
    return DynamicDiagnosis(kinds, scaling)
