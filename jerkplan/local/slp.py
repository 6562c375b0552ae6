"""Local polish of a feasible trajectory by sequential linear (or quadratic) programming.

Each iteration solves the problem's convex kinematic programme (`ConvexProgram`: exact,
because everything kinematic is linear in the knots) with the dynamic limits linearised
around the incumbent ``x`` inside an infinity-norm trust region ``|z - x| <= r``:

- The dynamic constraints are the problem's non-affine limits (torque, base force, moment,
  attitude), per grid sample, in the normalised form ``g(x) <= 0`` of `LimitSet.constraints`.
- Their Jacobian is `LimitSet.linearise`: central differences, the ``2 D + 1`` points in ONE
  vectorised motion call, which also gives each constraint's second differences; those make
  a back-off ``1/2 sum_d |g_dd| r^2`` that keeps the linearised step inside the true
  constraint to second order.
- Only constraints that can become active in the region are kept:
  ``g + sum_d |dg/dx_d| r >= -backoff``.
- The step is judged exactly (`Judge`: objective and `LimitSet.feasible`) at fractions 1,
  1/2, 1/4 of it, again in one call; the best improving feasible one is taken and the region
  grows on a full step, or shrinks fourfold when none is. It stops when the region is tiny,
  the objective stalls, or after ``max_iterations``.

The SLP stops, correctly, at a vertex (as many active rows as variables, positive
multipliers). A final local phase (`jerkplan.local.sqp`) then runs SLSQP on the epigraph
form and hops between neighbouring vertices of the sample grid.

The result is never worse than ``x0``. An infeasible ``x0`` is returned unchanged (the polish
improves feasible points). On a problem without dynamic limits the kinematic programme is the
whole problem and its optimum (restricted to the search box) is returned directly when it
improves on ``x0``.
"""

from __future__ import annotations

import numpy as np

from jerkplan.bound.program import ConvexProgram
from jerkplan.local.judge import Judge
from jerkplan.local.outcome import PolishResult, PolishSettings, PolishStop
from jerkplan.local.sqp import local_phase
from jerkplan.problem.model import FloatArray, Problem

DEFAULT_SETTINGS = PolishSettings()


def polish(
    problem: Problem, x0: FloatArray, settings: PolishSettings = DEFAULT_SETTINGS
) -> PolishResult:
    """Improve a feasible ``x0`` (shape (D,)) locally, never making it worse or infeasible.

    Args:
        problem: the problem, every limit of it.
        x0: the starting knots, shape (D,).
        settings: iteration limits, trust region and finite-difference step.

    Returns:
        the polished result; see the module docstring for the method.
    """
    program = ConvexProgram(problem)
    judge = Judge(problem, program.limit_set)
    lower, upper = program.lower, program.upper
    x = np.asarray(x0, dtype=np.float64).copy()

    def result(
        x: FloatArray, f: float, iterations: int, accepted: int, stop: PolishStop
    ) -> PolishResult:
        return PolishResult(x, f0, f, iterations, accepted, stop, evaluations=judge.evaluations)

    objective, feasible = judge(x[None, :])
    f0 = float(objective[0])
    if not feasible[0]:
        return result(x, f0, 0, 0, "infeasible-start")

    if not program.limit_set.needs_dynamics:
        solution = program.solve()
        if solution.status == "optimal" and solution.x is not None:
            candidate = np.clip(solution.x, lower, upper)
            objective, feasible = judge(candidate[None, :])
            if feasible[0] and objective[0] < f0:
                return result(candidate, float(objective[0]), 1, 1, "kinematic-optimum")
        return result(x, f0, 1, 0, "at-kinematic-optimum")

    f = f0
    radius = settings.radius
    accepted = 0
    iterations = 0
    stalls = 0
    stop: PolishStop = "iterations"
    while iterations < settings.max_iterations:
        if radius < settings.min_radius:
            stop = "trust-region"
            break
        iterations += 1
        g0, jacobian, curvature = judge.linearise(x, settings.step)  # (C,), (C, D), (C, D)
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
            radius = min(2.0 * radius, settings.max_radius)
        stalls = stalls + 1 if gain < 1e-10 * max(1.0, abs(f)) else 0
        if stalls >= 3:
            stop = "no-progress"
            break
    hops = 0
    sqp_improved = False
    if settings.sqp_iterations > 0:
        x, f, sqp_improved, hops = local_phase(program, judge, x, f, settings)
        accepted += int(sqp_improved) + hops
    return PolishResult(x, f0, f, iterations, accepted, stop, sqp_improved, hops, judge.evaluations)
