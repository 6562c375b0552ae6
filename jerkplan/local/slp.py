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
form and, with limits at the samples only, hops between neighbouring vertices of the sample
grid; with limits at every instant it restarts SLSQP while its reach stopped it.

The result is never worse than its start. An ``x0`` that breaks a limit is first taken to a
nearby feasible point by `jerkplan.local.restore.restore_feasibility`, and the polish starts
from there (``PolishResult.restoration``); when no feasible point is found near it, the
least-violating point found is returned (stop ``infeasible-start``). On a problem without
dynamic limits the kinematic programme is the whole problem and its optimum (restricted to
the search box) is returned directly when it improves on the start.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from jerkplan.bound.program import ConvexProgram
from jerkplan.limits import JudgementCache
from jerkplan.local.budget import UNLIMITED, Budget
from jerkplan.local.judge import BudgetSpentError, Judge
from jerkplan.local.outcome import PolishResult, PolishSettings, PolishStop
from jerkplan.local.restore import RestoreResult, restore_feasibility
from jerkplan.local.sqp import local_phase
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values

DEFAULT_SETTINGS = PolishSettings()


def polish(
    problem: Problem,
    x0: FloatArray,
    settings: PolishSettings = DEFAULT_SETTINGS,
    budget: Budget = UNLIMITED,
    on_improvement: Callable[[float, int], None] | None = None,
    cache: JudgementCache | None = None,
) -> PolishResult:
    """Improve ``x0`` (shape (D,)) locally, never making it worse or infeasible.

    Args:
        problem: the problem, every limit of it.
        x0: the starting knots, shape (D,); restored to feasibility first if it breaks a limit.
        settings: iteration limits, trust region and finite-difference step.
        budget: time and evaluations it may spend, restoration included (the judgement of
            ``x0`` is always made); when spent it stops (stop ``budget``) with the best
            feasible point so far.
        on_improvement: told ``(objective, evaluations so far)`` at the feasible start and at
            every improvement (for a caller that follows the incumbent as it goes).
        cache: the run's cold judgements (`JudgementCache`): the judgement of ``x0`` may be
            there already (the certificate's).

    Returns:
        the polished result; see the module docstring for the method.
    """
    program = ConvexProgram(problem)
    judge = Judge(problem, program.limit_set, budget, on_improvement, cache)
    x = np.asarray(x0, dtype=np.float64).copy()
    restoration: RestoreResult | None = None

    def result(
        x: FloatArray, f: float, iterations: int, accepted: int, stop: PolishStop
    ) -> PolishResult:
        return PolishResult(
            x,
            f0,
            f,
            iterations,
            accepted,
            stop,
            evaluations=judge.evaluations,
            restoration=restoration,
        )

    objective, feasible = judge(x[None, :], force=True)
    f0 = float(objective[0])
    if not feasible[0]:
        restoration = restore_feasibility(
            problem, x, settings.restore, judge=judge, program=program
        )
        x = restoration.x
        f0 = float(objective_values(problem.spline, x[None, :], problem.objective)[0])
        if not restoration.feasible:
            return result(x, f0, 0, 0, "infeasible-start")
    judge.improved(f0)

    if not program.limit_set.needs_dynamics:
        solution = program.solve()
        if solution.status == "optimal" and solution.x is not None:
            candidate = np.clip(solution.x, program.lower, program.upper)
            try:
                objective, feasible = judge(candidate[None, :])
            except BudgetSpentError:
                return result(x, f0, 1, 0, "budget")
            if feasible[0] and objective[0] < f0:
                judge.improved(float(objective[0]))
                return result(candidate, float(objective[0]), 1, 1, "kinematic-optimum")
        return result(x, f0, 1, 0, "at-kinematic-optimum")

    state = _SLPState(x, f0)
    try:
        stop = _slp(program, judge, state, settings)
    except BudgetSpentError:
        stop = "budget"
    x, f = state.x, state.f
    hops = restarts = 0
    sqp_improved = False
    if settings.sqp_iterations > 0 and stop != "budget":
        x, f, sqp_improved, hops, restarts = local_phase(program, judge, x, f, settings)
        state.accepted += int(sqp_improved) + hops + restarts
    return PolishResult(
        x,
        f0,
        f,
        state.iterations,
        state.accepted,
        stop,
        sqp_improved,
        hops,
        judge.evaluations,
        restoration,
        restarts,
    )


@dataclass
class _SLPState:
    """The SLP's incumbent ``x`` (D,) and objective ``f``, with its counters."""

    x: FloatArray
    f: float
    iterations: int = 0
    accepted: int = 0


def _slp(
    program: ConvexProgram, judge: Judge, state: _SLPState, settings: PolishSettings
) -> PolishStop:
    """The trust-region SLP from the feasible ``state.x`` (module docstring), in place.

    Returns why it stopped; `BudgetSpentError` from the judge leaves ``state`` at the last
    accepted point.
    """
    lower, upper = program.lower, program.upper
    radius = settings.radius
    stalls = 0
    while state.iterations < settings.max_iterations:
        if radius < settings.min_radius:
            return "trust-region"
        x, f = state.x, state.f
        lin = judge.linearise(x, settings.step)
        state.iterations += 1
        g0, jacobian, curvature = lin.values, lin.jacobian, lin.curvature  # (C,), (C, D) x2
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
        state.x, state.f = candidates[best], float(objective[best])
        state.accepted += 1
        judge.improved(state.f)
        if best == 0:
            radius = min(2.0 * radius, settings.max_radius)
        stalls = stalls + 1 if gain < 1e-10 * max(1.0, abs(state.f)) else 0
        if stalls >= 3:
            return "no-progress"
    return "iterations"
