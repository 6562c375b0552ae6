"""The shortest total duration at which a problem's kinematic limits can be met.

With the segment durations split in fixed fractions of a total T, and the start and goal at
rest (zero velocity and acceleration), a motion feasible at T stays feasible at any T' > T:
scaling time by T'/T keeps the positions and divides velocity, acceleration and jerk by
T'/T, (T'/T)^2 and (T'/T)^3, so the kinematic limits (position, velocity, acceleration,
jerk; symmetric about zero, or at least containing it) hold a fortiori and the knots stay
in the search box. Feasibility is then monotone in T, and each T is one linear programme
(`jerkplan.bound.lp.kinematic_bound` without the dynamic limits): `shortest_duration`
bisects it. The certificate is two-sided:

- at ``lower`` the programme is infeasible: no knots meet the limits even on the sample
  grid, so none meet them at every instant;
- at ``upper`` the programme's knots meet every kinematic limit at every instant (the
  `Certify` rule, the one that certifies a solve's optimum).

Torque and base limits are not modelled: ``upper`` is where the kinematics first allow
the motion, a lower bound on the shortest motion that meets every limit. Where the start
or goal moves, the scaling argument fails and the result is marked ``certified=False``
(both ends are still what the LP and the judgement found at those totals).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from jerkplan.bound.lp import kinematic_bound
from jerkplan.limits import Certify, LimitSet
from jerkplan.problem.model import FloatArray, JointBounds, Problem

RELATIVE_TOLERANCE = 1e-3
"""Bisection stops when ``upper - lower <= RELATIVE_TOLERANCE * upper``."""

MAX_DOUBLINGS = 20
"""Doublings of the total tried when the file's total is infeasible (a factor of 10^6)."""


@dataclass(frozen=True)
class ShortestDuration:
    """The bracket of the shortest kinematically feasible total duration, split fixed.

    Attributes:
        lower: s, a total at which the kinematic programme is infeasible (0 when every
            total tried down to ``upper`` / 2^20 was feasible).
        upper: s, a total at which the programme's knots meet every kinematic limit at every
            instant; None when even the largest total tried is infeasible.
        fractions: the fixed split, shape (m+1,), summing to 1.
        x: the knots feasible at ``upper``, shape (D,), or None.
        certified: whether monotonicity holds (start and goal at rest; velocity, acceleration
            and jerk limits and the knot velocity box containing zero), so that every total
            above ``upper`` is feasible and every one below ``lower`` is not.
        programmes: linear programmes solved.
    """

    lower: float
    upper: float | None
    fractions: FloatArray
    x: FloatArray | None
    certified: bool
    programmes: int


def _kinematic(problem: Problem, total: float, fractions: FloatArray) -> Problem:
    """``problem`` at total duration ``total`` with its split, without dynamic limits."""
    unset = np.full(problem.spline.n_joints, np.inf)
    limits = replace(
        problem.limits,
        tau=JointBounds(-unset, unset),
        base_force=float("inf"),
        base_moment=float("inf"),
        base_attitude=float("inf"),
    )
    spline = replace(problem.spline, durations=total * fractions)
    return replace(problem, spline=spline, limits=limits)


def _feasible_knots(problem: Problem) -> FloatArray | None:
    """The LP's knots when they meet every kinematic limit at every instant; None when the
    programme is infeasible. Raises RuntimeError when the LP is neither (unsupported)."""
    bound = kinematic_bound(problem)
    if bound.status == "infeasible":
        return None
    if bound.status != "optimal" or bound.x is None:
        raise RuntimeError(f"the kinematic programme could not be solved: {bound.message}")
    limit_set = LimitSet(problem, Certify())
    motion = limit_set.motion(bound.x[None, :], limit_set.create_data())
    if not bool(limit_set.feasible(motion)[0]):
        # the cutting planes make the LP's knots exact; a miss is a solver tolerance issue
        raise RuntimeError("the programme's knots break a kinematic limit between samples")
    return np.asarray(bound.x)


def shortest_duration(problem: Problem) -> ShortestDuration:
    """Bisect the total duration of ``problem`` (its split kept) to `RELATIVE_TOLERANCE`.

    Raises:
        RuntimeError: the programme could not be solved at some total.
    """
    spline = problem.spline
    durations = np.asarray(spline.durations, dtype=np.float64)
    total = float(durations.sum())
    fractions = durations / total
    limits = problem.limits
    around_zero = [limits.v, limits.a, limits.jerk, problem.search_v]
    at_rest = bool(
        np.all(spline.start.v == 0.0)
        and np.all(spline.start.a == 0.0)
        and np.all(spline.goal.v == 0.0)
        and np.all(spline.goal.a == 0.0)
        and all(np.all(b.lower <= 0.0) and np.all(b.upper >= 0.0) for b in around_zero)
    )
    count = 0

    def knots_at(t: float) -> FloatArray | None:
        nonlocal count
        count += 1
        return _feasible_knots(_kinematic(problem, t, fractions))

    x = knots_at(total)
    if x is None:  # grow until feasible
        lower, upper = total, None
        for _ in range(MAX_DOUBLINGS):
            candidate = 2.0 * lower
            x = knots_at(candidate)
            if x is not None:
                upper = candidate
                break
            lower = candidate
        if upper is None:
            return ShortestDuration(lower, None, fractions, None, at_rest, count)
    else:  # shrink until infeasible
        upper, lower = total, 0.0
        for _ in range(MAX_DOUBLINGS):
            candidate = upper / 2.0
            found = knots_at(candidate)
            if found is None:
                lower = candidate
                break
            upper, x = candidate, found
        if lower == 0.0:
            return ShortestDuration(0.0, upper, fractions, x, at_rest, count)
    while upper - lower > RELATIVE_TOLERANCE * upper:
        middle = 0.5 * (lower + upper)
        found = knots_at(middle)
        if found is None:
            lower = middle
        else:
            upper, x = middle, found
    return ShortestDuration(lower, upper, fractions, x, at_rest, count)
