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

The SLP stops, correctly, at a vertex (as many active rows as variables, positive
multipliers). A final local phase (`_local_phase`) then runs SLSQP (quasi-Newton Hessian of
the Lagrangian) on the epigraph form, for optima that are not vertices, and hops between
neighbouring vertices of the sample grid: the dynamic limits hold at grid samples only, so an
optimum typically pins the continuous limit between two adjacent samples, and the vertex with
the pin one sample along is another strict local optimum that can be better (planar2dof: the
joint-1 torque pinned at samples 79-80 gives 2.5083895, at 78-79 2.5083415). Every candidate
of that phase is judged exactly as above and kept only when it improves.

The result is never worse than ``x0``. An infeasible ``x0`` is returned unchanged (the polish
improves feasible points; making a point feasible is the GA's job). On a problem without
dynamic limits the kinematic programme is the whole problem and its optimum (restricted to
the search box) is returned directly when it improves on ``x0``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.bound.program import ConvexProgram
from jerkplan.planning.limits import FEASIBILITY_TOLERANCE, LimitChecker, SampledMotion, joint_scale
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values, segment_peak_jerk

_ACTIVE = 1e-6
"""A dynamic row within this (normalised) of its limit counts as active when hopping."""

_HOP_GAIN = 1e-10
"""Relative gain a hop must make: less is the same vertex again, to round-off."""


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
    sqp_iterations: int = 100,
    max_hops: int = 20,
    hop_reach: float = 0.1,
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
        sqp_iterations: SLSQP iterations per solve of the final local phase; 0 skips it.
        max_hops: vertex hops of the final local phase at most.
        hop_reach: each SLSQP solve keeps x within this of its start (decision units).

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
    if sqp_iterations > 0:
        x, f, hops, improved = _local_phase(
            problem, program, checker, judge, x, f, step, sqp_iterations, max_hops, hop_reach
        )
        accepted += improved
        if improved:
            message += "; SQP phase improved it"
        if hops:
            message += f" ({hops} hop(s) to a better neighbouring vertex)"
    return PolishResult(x, f0, f, iterations, accepted, message)


Judge = Callable[[FloatArray], tuple[FloatArray, NDArray[np.bool_]]]


def _local_phase(
    problem: Problem,
    program: ConvexProgram,
    checker: LimitChecker,
    judge: Judge,
    x: FloatArray,
    f: float,
    step: float,
    max_iterations: int,
    max_hops: int,
    reach: float,
) -> tuple[FloatArray, float, int, int]:
    """SQP from the SLP's point, then hops between neighbouring vertices of the sample grid.

    The torque and base limits hold at grid samples only, so the optimum usually pins the
    continuous limit with two adjacent samples, a strict vertex (as many active rows as
    variables, positive multipliers) the SLP stops at correctly. The neighbouring vertices,
    the pin moved one sample along, are local optima too and can be better. A hop drops one
    active dynamic row, re-solves (the peak slides off that sample and another row becomes
    active), then restores the row and re-solves from there; the result is kept only when
    the exact evaluation improves and meets every limit.

    Returns:
        ``(x, f, hops, improvements)``.
    """

    def better(candidate: FloatArray | None, gain: float) -> float | None:
        """Exact objective of a candidate that meets every limit and gains ``gain`` relative."""
        if candidate is None:
            return None
        objective, feasible = judge(candidate[None, :])
        value = float(objective[0])
        return value if feasible[0] and value < f - gain * max(1.0, abs(f)) else None

    improvements = 0
    candidate = _sqp_phase(problem, program, checker, x, step, max_iterations, reach)
    value = better(candidate, 0.0)
    if candidate is not None and value is not None:
        x, f = candidate, value
        improvements += 1
    hops = 0
    while hops < max_hops:
        g = dynamic_constraints(problem, checker.motion(x[None, :]))[0]
        order = np.argsort(-g)
        moved = False
        for k in order[g[order] >= -_ACTIVE]:
            relaxed = _sqp_phase(problem, program, checker, x, step, max_iterations, reach, int(k))
            if relaxed is None:
                continue
            candidate = _sqp_phase(problem, program, checker, relaxed, step, max_iterations, reach)
            value = better(candidate, _HOP_GAIN)
            if candidate is not None and value is not None:
                x, f = candidate, value
                moved = True
                break
        if not moved:
            break
        hops += 1
        improvements += 1
    return x, f, hops, improvements


def _sqp_phase(
    problem: Problem,
    program: ConvexProgram,
    checker: LimitChecker,
    x: FloatArray,
    step: float,
    max_iterations: int,
    reach: float,
    dropped: int | None = None,
) -> FloatArray | None:
    """SLSQP (quasi-Newton Hessian of the Lagrangian) on the epigraph form, from ``x``.

    Variables ``(x, s)``: ``s`` the per-segment peaks (one in all for ``peak``; none for
    ``squared-integral``, whose quadratic is the objective itself), ``x`` kept within
    ``reach`` of its start. Linear rows: the kinematic limits that can become active there,
    and jerk at both ends of every segment ``|jerk_ij(0 or 1)| <= s_i``. Smooth nonlinear
    rows: jerk at each parabola's clipped vertex (gradient by the envelope theorem, exact)
    and the dynamic constraints ``g(x) <= 0`` that can become active there (second-order
    estimate; the caller judges exactly), less the ``dropped`` one. Their values come from
    `LimitChecker.motion` on ``x``, their Jacobian from ONE vectorised call on
    ``x, x +- h e_d`` (central differences), only where SLSQP asks for it.

    Returns:
        SLSQP's final knots (to be judged exactly by the caller), or None when it failed.
    """
    from scipy.optimize import minimize

    spline = problem.spline
    kind = problem.objective
    D = x.size
    S, n = spline.n_segments, spline.n_joints
    jerk_matrix = program.jerk_matrix  # (D, S, n, 3)
    jerk_offset = program.jerk_offset  # (S, n, 3)
    epigraph = kind != "squared-integral"
    n_s = (S if kind == "segment-peak-sum" else 1) if epigraph else 0
    per_segment = kind == "segment-peak-sum"
    segment_column = np.arange(S) if per_segment else np.zeros(S, dtype=np.int64)
    lower = np.maximum(program.lower, x - reach)
    upper = np.minimum(program.upper, x + reach)

    # linear rows A z <= b (scaled), z = (x, s): kinematic rows that can bind in the box
    limit_A, limit_b = program.limit_A, program.limit_b
    reachable = limit_A @ x - limit_b + np.abs(limit_A).sum(axis=1) * reach >= 0.0
    n_reachable = int(reachable.sum())
    rows: list[FloatArray] = [np.hstack([limit_A[reachable], np.zeros((n_reachable, n_s))])]
    rhs: list[FloatArray] = [limit_b[reachable]]
    if epigraph:
        s_cols = np.zeros((S, n, n_s))
        s_cols[np.arange(S), :, segment_column] = 1.0
        for t in (0.0, 1.0):
            basis = np.array([1.0, t, t * t])
            row_x = np.moveaxis(jerk_matrix @ basis, 0, -1)  # (S, n, D)
            c = jerk_offset @ basis  # (S, n)
            for sign in (1.0, -1.0):
                rows.append(np.concatenate([sign * row_x, -s_cols], axis=-1).reshape(-1, D + n_s))
                rhs.append((-sign * c).reshape(-1))
    A_lin = np.concatenate(rows)
    b_lin = np.concatenate(rhs)
    scale = np.abs(A_lin).max(axis=1)
    scale = np.where(scale > 0.0, scale, 1.0)
    A_lin, b_lin = A_lin / scale[:, None], b_lin / scale

    perturb = np.concatenate([np.zeros((1, D)), step * np.eye(D), -step * np.eye(D)])

    def sampled(X: FloatArray) -> FloatArray:
        return dynamic_constraints(problem, checker.motion(X))

    # dynamic rows that can bind in the box (first- and second-order reach from x)
    g_all = sampled(x + perturb)
    jacobian = ((g_all[1 : D + 1] - g_all[D + 1 :]) / (2.0 * step)).T
    curvature = np.abs(g_all[1 : D + 1] + g_all[D + 1 :] - 2.0 * g_all[0]).T / step**2
    rows_kept = g_all[0] + np.abs(jacobian).sum(axis=1) * reach + curvature.sum(axis=1) * reach**2
    kept = rows_kept >= -_ACTIVE
    if dropped is not None:
        kept[dropped] = False

    def dynamic_value(z: FloatArray) -> FloatArray:
        return np.asarray(sampled(z[None, :D])[0, kept])

    def dynamic_jacobian(z: FloatArray) -> FloatArray:
        g = sampled(z[:D] + perturb)[:, kept]
        return ((g[1 : D + 1] - g[D + 1 :]) / (2.0 * step)).T  # (C, D)

    def vertex(z: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Jerk at each clipped parabola vertex, (S*n,), and its gradient in x, (S*n, D)."""
        poly = np.einsum("d,dsjk->sjk", z[:D], jerk_matrix) + jerk_offset
        p1, p2 = poly[..., 1], poly[..., 2]
        safe = np.where(p2 != 0.0, p2, 1.0)
        t = np.where(p2 != 0.0, np.clip(-p1 / (2.0 * safe), 0.0, 1.0), 0.0)
        basis = np.stack([np.ones_like(t), t, t * t], axis=-1)  # (S, n, 3)
        value = np.sum(poly * basis, axis=-1).reshape(-1)
        grad = np.einsum("dsjk,sjk->sjd", jerk_matrix, basis).reshape(-1, D)
        return value, grad

    vertex_s = np.zeros((S * n, n_s))
    if epigraph:
        vertex_s[np.arange(S * n), np.repeat(segment_column, n)] = 1.0

    def nonlinear(z: FloatArray) -> FloatArray:
        parts = [-dynamic_value(z)]
        if epigraph:
            value, _ = vertex(z)
            s_rep = vertex_s @ z[D:]
            parts += [s_rep - value, s_rep + value]
        return np.concatenate(parts)

    def nonlinear_jac(z: FloatArray) -> FloatArray:
        jac = dynamic_jacobian(z)
        parts = [np.hstack([-jac, np.zeros((jac.shape[0], n_s))])]
        if epigraph:
            _, grad = vertex(z)
            parts += [np.hstack([-grad, vertex_s]), np.hstack([grad, vertex_s])]
        return np.concatenate(parts)

    if epigraph:
        peaks = segment_peak_jerk(spline.jerk_polynomials(x[None, :]))[0].max(axis=1)  # (S,)
        s0 = peaks if per_segment else np.array([peaks.max()])
        z0 = np.concatenate([x, s0])
        cost = np.concatenate([np.zeros(D), np.ones(n_s)])

        def fun(z: FloatArray) -> tuple[float, FloatArray]:
            return float(cost @ z), cost

    else:
        H, g_lin, const = program.quadratic()
        z0 = x.copy()

        def fun(z: FloatArray) -> tuple[float, FloatArray]:
            return float(0.5 * z @ H @ z + g_lin @ z + const), H @ z + g_lin

    bounds: list[tuple[float, float | None]] = [
        (float(lo), float(hi)) for lo, hi in zip(lower, upper, strict=True)
    ]
    bounds += [(0.0, None)] * n_s
    constraints = [
        {"type": "ineq", "fun": lambda z: b_lin - A_lin @ z, "jac": lambda z: -A_lin},
        {"type": "ineq", "fun": nonlinear, "jac": nonlinear_jac},
    ]
    try:
        result = minimize(
            fun,
            z0,
            jac=True,
            method="SLSQP",
            bounds=bounds,
            constraints=constraints,
            options={"maxiter": max_iterations, "ftol": 1e-12},
        )
    except (ValueError, np.linalg.LinAlgError):  # pragma: no cover - solver failure
        return None
    z = np.asarray(result.x, dtype=np.float64)
    if not np.all(np.isfinite(z)):
        return None
    return np.clip(z[:D], program.lower, program.upper)
