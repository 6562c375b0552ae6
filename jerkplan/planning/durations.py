"""The inner problem of the outer search over durations: a problem at given durations, and
the uniform time scaling of a knot set.

With the durations fixed, a problem is today's affine one, with every guarantee it has
(bound, certificate, exact judgement). Uniform time scaling by s (every duration times s)
keeps a path's positions and divides its velocity, acceleration and jerk by s, s^2 and s^3;
with zero gravity the joint torques (M(q) qdd + C(q, qd) qd) and the base's force and
moment scale by 1/s^2 too, and the base attitude (a function of the path under zero
momentum) does not change. The knot set (q_k, v_k) at durations d becomes (q_k, v_k / s)
at s d: it is the same path when the start and goal are at rest (zero velocity and
acceleration), and then a motion feasible at total T is feasible at every s T with s >= 1
whenever every limit holds zero in its range.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from jerkplan.limits import Certify, JudgementCache, LimitSet
from jerkplan.problem.model import FloatArray, Problem

SCALING_TOLERANCE = 1e-4
"""`shortest_scaling` stops when its bracket is narrower than this (relative)."""


def at_durations(problem: Problem, durations: FloatArray) -> Problem:
    """``problem`` with fixed ``durations`` (shape (m+1,), s), minimising its jerk objective
    alone: the inner problem of the outer search, whose config records those durations."""
    durations = np.asarray(durations, dtype=np.float64)
    spline = replace(problem.spline, durations=durations)
    config = {**problem.config, "task": {**problem.config["task"], "durations": durations.tolist()}}
    return replace(problem, spline=spline, config=config, objectives=())


def at_rest(problem: Problem) -> bool:
    """Whether uniform time scaling maps feasible motions to feasible motions above s = 1:
    start and goal at rest, and the velocity, acceleration, jerk and knot-velocity ranges
    holding zero (torque and base ranges always do)."""
    spline, limits = problem.spline, problem.limits
    around_zero = (limits.v, limits.a, limits.jerk, limits.tau, problem.search_v)
    return bool(
        np.all(spline.start.v == 0.0)
        and np.all(spline.start.a == 0.0)
        and np.all(spline.goal.v == 0.0)
        and np.all(spline.goal.a == 0.0)
        and all(np.all(b.lower <= 0.0) and np.all(b.upper >= 0.0) for b in around_zero)
    )


def scale_knots(problem: Problem, x: FloatArray, s: float) -> FloatArray:
    """Knots ``x`` (shape (D,)) of ``problem`` after scaling time by ``s``: positions kept,
    velocities divided by ``s`` (the same path when start and goal are at rest; an
    end-effector goal's final positions, the last n entries, kept too)."""
    half = problem.spline.n_knots * problem.spline.n_joints
    scaled = np.array(x, dtype=np.float64)
    scaled[half : 2 * half] /= s
    return scaled


def judge(problem: Problem, X: FloatArray, cache: JudgementCache | None = None) -> FloatArray:
    """Exact feasibility (the `Certify` rule: every limit at every instant) of knot sets
    ``X`` (P, D) of ``problem``: a boolean array (P,)."""
    limit_set = LimitSet(problem, Certify())
    data = limit_set.create_data(cache)
    return np.asarray(limit_set.feasible(limit_set.motion(np.atleast_2d(X), data)))


def scaled_feasible(problem: Problem, x: FloatArray, s: float) -> bool:
    """Whether the motion ``x`` (D,) of ``problem`` with every duration times ``s`` (the same
    path, `scale_knots`) meets every limit at every instant (exact judgement)."""
    scaled = at_durations(problem, s * problem.spline.durations)
    return bool(judge(scaled, scale_knots(problem, x, s)[None, :])[0])


def shortest_scaling(
    problem: Problem, x: FloatArray, lowest: float, tolerance: float = SCALING_TOLERANCE
) -> tuple[float, int]:
    """The smallest scaling s in [``lowest``, 1] at which ``x`` (feasible at s = 1) stays
    feasible, by bisection on the exact judgement (monotone when `at_rest`), to
    ``tolerance``; and the judgements made. The answer is always a judged-feasible s."""
    judged = 0

    def feasible(s: float) -> bool:
        nonlocal judged
        judged += 1
        return scaled_feasible(problem, x, s)

    upper, lower = 1.0, float(lowest)
    if lower >= upper:
        return 1.0, judged
    if feasible(lower):
        return lower, judged
    while upper - lower > tolerance * upper:
        middle = 0.5 * (lower + upper)
        if feasible(middle):
            upper = middle
        else:
            lower = middle
    return upper, judged
