"""Local polish of a feasible trajectory by sequential linear (or quadratic) programming.

Each iteration solves the problem's convex kinematic programme (`ConvexProgram`: exact,
because everything kinematic is linear in the knots) with the dynamic limits linearised
around the incumbent ``x`` inside an infinity-norm trust region ``|z - x| <= r``:

- The dynamic constraints are, per grid sample, the joint torques against their bounds, the
  norms of the base force and moment against theirs and the base attitude against its limit,
  each normalised exactly as `LimitChecker.violations` normalises them, ``g(x) <= 0``.
- Their Jacobian comes from central differences: the ``2 D + 1`` points ``x``, ``x +- h e_d``
  go through ONE vectorised `LimitChecker.motion` call. The same call gives each
  constraint's second differences, which make a back-off ``1/2 sum_d |g_dd| r^2`` that keeps
  the linearised step inside the true constraint to second order.
- Only constraints that can become active in the region are kept:
  ``g + sum_d |dg/dx_d| r >= -backoff``.
- The step is judged exactly (`objective_values` and `LimitChecker.violations` at most
  `FEASIBILITY_TOLERANCE`) at fractions 1, 1/2, 1/4 of it, again in one call; the best
  improving feasible one is taken and the region grows on a full step, or shrinks fourfold
  when none is. It stops when the region is tiny, the objective stalls, or after
  ``max_iterations``.

The result is never worse than ``x0``. An infeasible ``x0`` is returned unchanged (the polish
improves feasible points; making a point feasible is the GA's job). On a problem without
dynamic limits the kinematic programme is the whole problem and its optimum (restricted to
the search box) is returned directly when it improves on ``x0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.bound.program import ConvexProgram
from jerkplan.planning.limits import FEASIBILITY_TOLERANCE, LimitChecker, SampledMotion, joint_scale
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values


@dataclass(frozen=True)
class PolishResult:
    """Outcome of `polish`.

    Attributes:
        x: the polished decision vector, shape (D,); ``x0`` itself when nothing improved.
        objective_before, objective_after: exact objectives of ``x0`` and ``x``
            (objective unit); ``objective_after <= objective_before`` always.
        iterations: programmes solved.
        accepted: steps accepted.
        message: why it stopped.
    """

    x: FloatArray
    objective_before: float
    objective_after: float
    iterations: int
    accepted: int
    message: str


def dynamic_constraints(problem: Problem, motion: SampledMotion) -> FloatArray:
    """Normalised dynamic constraint values ``g <= 0`` of P trajectories, shape (P, C).

    Columns: torque upper and lower bounds per sample and joint (finite ones), then base force,
    base moment and base attitude per sample (those that are set); each divided as in
    `LimitChecker.violations`, so ``max(g, 0)`` is the normalised violation of that sample.
    """
    limits = problem.limits
    population = motion.samples.shape[0]
    columns: list[FloatArray] = []
    if motion.tau is not None and limits.tau.is_set:
        tau = motion.tau.reshape(population, -1, motion.tau.shape[-1])  # (P, S*Ns, n)
        scale = joint_scale(limits.tau)
        for bound, sign in ((limits.tau.upper, 1.0), (limits.tau.lower, -1.0)):
            finite = np.isfinite(bound)
            if finite.any():
                g = sign * (tau - bound) / scale
                columns.append(g[:, :, finite].reshape(population, -1))
    for values, limit in (
        (motion.base_force, limits.base_force),
        (motion.base_moment, limits.base_moment),
        (motion.base_attitude, limits.base_attitude),
    ):
        if values is not None and np.isfinite(limit):
            columns.append((values.reshape(population, -1) - limit) / limit)
    if not columns:
        return np.zeros((population, 0))
    return np.concatenate(columns, axis=1)


def polish(
    problem: Problem,
    x0: FloatArray,
    *,
    max_iterations: int = 60,
    radius: float = 0.1,
    min_radius: float = 1e-7,
    max_radius: float = 1.0,
    step: float = 1e-5,
) -> PolishResult:
    """Improve a feasible ``x0`` (shape (D,)) locally, never making it worse or infeasible.

    Args:
        problem: the problem, every limit of it.
        x0: the starting knots, shape (D,).
        max_iterations: programmes solved at most.
        radius: initial trust-region half-width, in decision units (rad, rad/s).
        min_radius: stop once the region is smaller.
        max_radius: the region never grows beyond this (the linearisation's reach).
        step: finite-difference step h for the dynamic Jacobian (decision units).

    Returns:
        the polished result; see the module docstring for the method.
    """
    spline = problem.spline
    kind = problem.objective
    checker = LimitChecker(problem)
    program = ConvexProgram(problem)
    lower, upper = program.lower, program.upper
    x = np.asarray(x0, dtype=np.float64).copy()

    def judge(X: FloatArray) -> tuple[FloatArray, NDArray[np.bool_]]:
        objective = objective_values(spline, X, kind)
        feasible = checker.violations(checker.motion(X)).max(axis=1) <= FEASIBILITY_TOLERANCE
        return objective, feasible

    objective, feasible = judge(x[None, :])
    f0 = float(objective[0])
    if not feasible[0]:
        return PolishResult(x, f0, f0, 0, 0, "x0 violates a limit; returned unchanged")

    if not problem.limits.needs_dynamics:
        solution = program.solve()
        if solution.status == "optimal" and solution.x is not None:
            candidate = np.clip(solution.x, lower, upper)
            objective, feasible = judge(candidate[None, :])
            if feasible[0] and objective[0] < f0:
                return PolishResult(
                    candidate, f0, float(objective[0]), 1, 1, "kinematic optimum (exact)"
                )
        return PolishResult(x, f0, f0, 1, 0, "x0 is already the kinematic optimum")

    D = x.size
    f = f0
    accepted = 0
    iterations = 0
    stalls = 0
    message = f"stopped after {max_iterations} iterations"
    perturb = np.concatenate([np.zeros((1, D)), step * np.eye(D), -step * np.eye(D)])
    while iterations < max_iterations:
        if radius < min_radius:
            message = f"trust region below {min_radius:g}"
            break
        iterations += 1
        g_all = dynamic_constraints(problem, checker.motion(x + perturb))  # (2D+1, C)
        g0 = g_all[0]
        plus, minus = g_all[1 : D + 1], g_all[D + 1 :]
        jacobian = ((plus - minus) / (2.0 * step)).T  # (C, D)
        curvature = np.abs(plus + minus - 2.0 * g0).T / step**2  # (C, D)
        backoff = 0.5 * curvature.sum(axis=1) * radius**2
        reach = g0 + np.abs(jacobian).sum(axis=1) * radius
        near = reach >= -backoff
        # g0 + J (z - x) + backoff <= 0, i.e. J z <= J x - g0 - backoff
        extra_A = jacobian[near]
        extra_b = extra_A @ x - g0[near] - backoff[near]
        box_lower = np.maximum(lower, x - radius)
        box_upper = np.minimum(upper, x + radius)
        solution = program.solve(extra_A, extra_b, box_lower, box_upper)
        if solution.status != "optimal" or solution.x is None:
            radius *= 0.25
            continue
        direction = solution.x - x
        fractions = np.array([1.0, 0.5, 0.25])
        candidates = x + fractions[:, None] * direction
        objective, feasible = judge(candidates)
        improving = feasible & (objective < f - 1e-13 * max(1.0, abs(f)))
        if not improving.any():
            radius *= 0.25
            continue
        best = int(np.argmin(np.where(improving, objective, np.inf)))
        gain = f - float(objective[best])
        x, f = candidates[best], float(objective[best])
        accepted += 1
        if best == 0:
            radius = min(2.0 * radius, max_radius)
        stalls = stalls + 1 if gain < 1e-10 * max(1.0, abs(f)) else 0
        if stalls >= 3:
            message = "no further progress"
            break
    return PolishResult(x, f0, f, iterations, accepted, message)
