"""Feasibility restoration: from a point that breaks limits to a nearby one that meets them all.

The LP optimum of the kinematic relaxation (`jerkplan.bound.lp`) is the best information there
is about where the optimum lies, but it usually breaks a torque or base limit. This module
takes such a point ``x0`` to a nearby point that meets every limit, so that the polish can run
from there, by sequential linear programming on the *violation*:

- the measure is the largest normalised constraint ``m(x) = max_c g_c(x)`` over every set
  limit (`LimitSet.constraints` of `LimitSet.active`, kinematic and dynamic alike), so
  ``m(x) <= FEASIBILITY_TOLERANCE`` is exactly `LimitSet.feasible`;
- each iteration linearises the dynamic limits at ``x`` (`LimitSet.linearise`: central
  differences, ``2 D + 1`` trajectories in ONE vectorised motion call), with the back-off
  ``1/2 sum_d |d2g_c/dx_d^2| r^2`` that keeps the model conservative to second order inside
  the trust region ``|z - x| <= r``, takes the kinematic (affine) limits as their exact
  linear rows at the grid samples (`Limit.affine_rows`, normalised), and solves two linear
  programmes:

  1. the *elastic* one, ``min t + proximity * mean_d |z_d - x_d| / width_d`` subject to
     ``g_c(x) + dg_c/dx (z - x) + backoff_c <= t``, ``t >= -margin``, the region and the
     search box: ``t*`` is the least violation the model can reach in the region, and its
     ``z_v`` the shortest step that reaches it;
  2. the *objective* one: the problem's own convex kinematic programme (`ConvexProgram`, the
     kinematic limits exact in continuous time) with the dynamic rows held at the level
     ``tau = 0`` when ``t* <= 0`` (the region holds a feasible point: take the one of least
     objective) and else ``tau = t* + relax (m - t*)``: the least objective among the steps
     that make most of the possible progress. This keeps the objective near the LP
     optimum's instead of wandering.

- both steps are judged exactly in one call (``z_o``, and ``z_v`` at fractions 1, 1/2, 1/4):
  ``z_o`` is taken when it achieves at least a quarter of the intended decrease of ``m``,
  else the best ``z_v`` fraction if it reduces ``m``, else the region shrinks fourfold; it
  doubles after a full step. It stops as soon as a point is feasible; when even a tiny region
  cannot reduce ``m`` (``stationary``: a local minimum of the violation, no feasible point
  near ``x0``); or after ``max_iterations``.

The result is the least-violating point seen, so when no feasible point is found it says which
limits stay broken and by how much (`LimitSet.violations` of ``x``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.optimize import linprog

from jerkplan.bound.program import ConvexProgram
from jerkplan.limits import FEASIBILITY_TOLERANCE, JudgementCache, LimitSet
from jerkplan.local.budget import UNLIMITED, Budget
from jerkplan.local.judge import BudgetSpentError, Judge
from jerkplan.problem.model import FloatArray, Problem

RestoreStop = Literal[
    "feasible", "already-feasible", "stationary", "trust-region", "iterations", "budget"
]
"""Why restoration stopped: a feasible point was reached; ``x0`` met every limit already; the
linear model cannot reduce the violation (a local minimum of it); the trust region fell below
``min_radius``; ``max_iterations`` programmes were solved; the time or evaluation budget ran
out."""

_STOP_TEXT: dict[RestoreStop, str] = {
    "feasible": "a feasible point was found near x0",
    "already-feasible": "x0 meets every limit",
    "stationary": "the violation is at a local minimum: no feasible point near x0",
    "trust-region": "trust region below its minimum before a feasible point was found",
    "iterations": "stopped at the iteration limit before a feasible point was found",
    "budget": "the time or evaluation budget ran out before a feasible point was found",
}


@dataclass(frozen=True)
class RestoreSettings:
    """Settings of `restore_feasibility`; decision units are rad and rad/s.

    Attributes:
        max_iterations: linear programmes solved at most.
        radius: initial trust-region half-width (infinity norm).
        min_radius: give up once the region is smaller.
        max_radius: the region never grows beyond this.
        step: finite-difference step h of the Jacobian.
        margin: the programme aims at ``g <= -margin`` (normalised), a little inside every
            limit, so that the linearisation's error does not leave the step just outside.
        proximity: weight of the mean normalised step length against the violation ``t``.
        relax: fraction of the gap ``m - t*`` the objective programme may leave unclosed.
    """

    max_iterations: int = 60
    radius: float = 0.05
    min_radius: float = 1e-7
    max_radius: float = 1.0
    step: float = 1e-5
    margin: float = 1e-6
    proximity: float = 1e-4
    relax: float = 0.1


@dataclass(frozen=True)
class RestoreResult:
    """Outcome of `restore_feasibility`.

    Attributes:
        x: the least-violating point found, shape (D,); feasible when ``feasible``.
        feasible: ``x`` meets every limit (`LimitSet.feasible`).
        violation_before, violation_after: largest normalised violation of ``x0`` and ``x``,
            ``>= 0`` (0 = met).
        iterations: linear programmes solved.
        stop: why it stopped.
        evaluations: trajectories whose motion (and dynamics) it computed.
    """

    x: FloatArray
    feasible: bool
    violation_before: float
    violation_after: float
    iterations: int
    stop: RestoreStop
    evaluations: int

    @property
    def message(self) -> str:
        """What happened, in words."""
        return _STOP_TEXT[self.stop]


DEFAULT_RESTORE = RestoreSettings()


def restore_feasibility(
    problem: Problem,
    x0: FloatArray,
    settings: RestoreSettings = DEFAULT_RESTORE,
    *,
    judge: Judge | None = None,
    program: ConvexProgram | None = None,
    budget: Budget = UNLIMITED,
    cache: JudgementCache | None = None,
) -> RestoreResult:
    """Move ``x0`` (shape (D,)) to a nearby point that meets every limit of ``problem``.

    Args:
        problem: the problem; every limit that `LimitSet` holds is restored.
        x0: the starting knots, shape (D,), e.g. the LP optimum.
        settings: iteration limits, trust region, finite-difference step.
        judge: the counter to charge the evaluations to (a fresh one if None).
        program: the problem's kinematic programme, if already built.
        budget: time and evaluations it may spend, for a judge it makes; a given ``judge``
            carries its own budget.
        cache: the run's cold judgements (`JudgementCache`), for a judge it makes.

    Returns:
        the least-violating point found (``x0`` itself when nothing reduced the violation);
        see the module docstring for the method.
    """
    if program is None:
        program = ConvexProgram(problem)
    if judge is None:
        judge = Judge(problem, program.limit_set, budget, cache=cache)
    start = judge.evaluations
    lower, upper = program.lower, program.upper
    width = np.maximum(upper - lower, 1e-12)
    x = np.clip(np.asarray(x0, dtype=np.float64), lower, upper)

    def result(x: FloatArray, m: float, iterations: int, stop: RestoreStop) -> RestoreResult:
        return RestoreResult(
            x=x,
            feasible=m <= FEASIBILITY_TOLERANCE,
            violation_before=max(m0, 0.0),
            violation_after=max(m, 0.0),
            iterations=iterations,
            stop=stop,
            evaluations=judge.evaluations - start,
        )

    m0 = float(judge.merit(x[None, :], force=True)[0])
    if m0 <= FEASIBILITY_TOLERANCE:
        return result(x, m0, 0, "already-feasible")
    kinematic = _kinematic_rows(judge.limit_set)
    m = m0
    radius = settings.radius
    stop: RestoreStop = "iterations"
    iterations = 0
    stationary = False
    try:
        while iterations < settings.max_iterations:
            if radius < settings.min_radius:
                stop = "stationary" if stationary else "trust-region"
                break
            step = _iteration(judge, program, kinematic, x, m, radius, width, settings)
            iterations += 1
            stationary = step is _STATIONARY
            if step is None or step is _STATIONARY:
                radius *= 0.25
                continue
            x, m, full = step
            if m <= FEASIBILITY_TOLERANCE:
                stop = "feasible"
                break
            if full:
                radius = min(2.0 * radius, settings.max_radius)
    except BudgetSpentError:
        stop = "budget"
    return result(x, m, iterations, stop)


_STATIONARY = (np.zeros(0), np.inf, False)
"""`_iteration`'s answer when the model itself cannot reduce the violation in the region."""


def _kinematic_rows(limit_set: LimitSet) -> tuple[FloatArray, FloatArray]:
    """The affine limits at the grid samples as normalised rows ``A x - b <= 0`` (R, D), (R,).

    Exact linear rows for the elastic programme (a relaxation of the continuous-time limits,
    which the objective programme and the exact judgement hold); rows no ``x`` moves dropped.
    """
    spline = limit_set.problem.spline
    rows: list[FloatArray] = []
    rhs: list[FloatArray] = []
    for limit in limit_set.affine:
        A, b = limit.affine_rows(spline)
        channel, _, _ = limit.sides
        scale = np.tile(limit.scale[channel], A.shape[0] // max(channel.size, 1))
        moves = np.any(A != 0.0, axis=1)
        rows.append(A[moves] / scale[moves, None])
        rhs.append(b[moves] / scale[moves])
    if not rows:
        return np.zeros((0, spline.dimension)), np.zeros(0)
    return np.concatenate(rows), np.concatenate(rhs)


def _iteration(
    judge: Judge,
    program: ConvexProgram,
    kinematic: tuple[FloatArray, FloatArray],
    x: FloatArray,
    m: float,
    radius: float,
    width: FloatArray,
    settings: RestoreSettings,
) -> tuple[FloatArray, float, bool] | None:
    """One step from ``x`` (D,) of violation ``m`` in the region of ``radius``.

    ``kinematic``: `_kinematic_rows`. The dynamic limits are linearised by central differences
    (their back-off keeps the model conservative); the elastic programme sees both, the
    objective programme holds the dynamic rows (its own kinematic limits are exact). Returns
    ``(x, m, full)`` of the step taken (``full``: a full step), None when no candidate reduced
    ``m``, or `_STATIONARY`.
    """
    lower, upper = program.lower, program.upper
    limit_set = judge.limit_set
    kinematic_A, kinematic_b = kinematic
    if limit_set.dynamic:
        lin = judge.linearise(x, settings.step, limit_set.dynamic)
        dynamic_level = lin.values + 0.5 * lin.curvature.sum(axis=1) * radius**2  # backed off
        dynamic_J = lin.jacobian  # (C, D)
    else:
        dynamic_level, dynamic_J = np.zeros(0), np.zeros((0, x.size))
    jacobian = np.concatenate([dynamic_J, kinematic_A])
    level = np.concatenate([dynamic_level, kinematic_A @ x - kinematic_b])
    dynamic = np.arange(level.size) < dynamic_level.size
    reach = level + np.abs(jacobian).sum(axis=1) * radius
    near = reach >= -settings.margin
    box_lower = np.maximum(lower, x - radius)
    box_upper = np.minimum(upper, x + radius)
    elastic = _elastic_step(jacobian[near], level[near], x, box_lower, box_upper, width, settings)
    if elastic is None:
        return None
    z_v, least = elastic
    if least >= m - 1e-12 * max(1.0, abs(m)):
        # the model (its back-off shrinks as r^2) reduces nothing: a smaller region; once even
        # a tiny one reduces nothing, x is a local minimum of m
        return _STATIONARY
    tau = 0.0 if least <= 0.0 else least + settings.relax * (m - least)
    held = near & dynamic & (reach >= tau - settings.margin)
    # level + J (z - x) <= tau, i.e. J z <= J x - level + tau
    extra_A = jacobian[held]
    solved = program.solve(extra_A, extra_A @ x - level[held] + tau, box_lower, box_upper)
    z_o = solved.x if solved.status == "optimal" and solved.x is not None else None
    steps = [x + fraction * (z_v - x) for fraction in (1.0, 0.5, 0.25)]
    candidates = np.array(steps if z_o is None else [np.clip(z_o, lower, upper), *steps])
    merit = judge.merit(candidates)
    wanted = m - 0.25 * (m - max(tau, -settings.margin))
    if z_o is not None and merit[0] <= wanted:
        chosen, full = 0, True
    else:
        first = 0 if z_o is None else 1
        chosen = first + int(np.argmin(merit[first:]))
        full = chosen == first
    if not merit[chosen] < m:
        return None
    return candidates[chosen], float(merit[chosen]), full


def _elastic_step(
    jacobian: FloatArray,
    offset: FloatArray,
    x: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    width: FloatArray,
    settings: RestoreSettings,
) -> tuple[FloatArray, float] | None:
    """Solve the elastic programme in ``(z, t, u)``; ``(z, t)`` or None when HiGHS fails.

    Rows: ``J z - t <= J x - offset`` (``offset``, shape (C,): the backed-off model value
    at x; J (C, D)) and ``+-(z - x) / width - u <= 0``. Bounds: ``z`` in [lower, upper],
    ``t >= -margin``, ``u >= 0``. Cost ``t + proximity * mean(u)``.
    """
    D = x.size
    C = jacobian.shape[0]
    if C == 0:
        return x.copy(), -settings.margin
    scale = np.maximum(np.abs(jacobian).max(axis=1), 1.0)
    rows_g = np.hstack([jacobian, -np.ones((C, 1)), np.zeros((C, D))]) / scale[:, None]
    rhs_g = (jacobian @ x - offset) / scale
    inverse = np.diag(1.0 / width)
    rows_u = np.vstack(
        [
            np.hstack([inverse, np.zeros((D, 1)), -np.eye(D)]),
            np.hstack([-inverse, np.zeros((D, 1)), -np.eye(D)]),
        ]
    )
    rhs_u = np.concatenate([x / width, -x / width])
    cost = np.concatenate([np.zeros(D), [1.0], np.full(D, settings.proximity / D)])
    bounds = np.concatenate(
        [
            np.stack([lower, upper], axis=1),
            [[-settings.margin, np.inf]],
            np.tile([0.0, np.inf], (D, 1)),
        ]
    )
    solution = linprog(
        cost,
        A_ub=np.vstack([rows_g, rows_u]),
        b_ub=np.concatenate([rhs_g, rhs_u]),
        bounds=bounds,
        method="highs",
    )
    if solution.status != 0 or solution.x is None:
        return None
    z = np.clip(np.asarray(solution.x[:D], dtype=np.float64), lower, upper)
    return z, float(solution.x[D])
