"""The polish's final local phase: SLSQP on the epigraph form, then vertex hops or restarts.

When the dynamic limits hold at grid samples only (the `Grid` rule), an optimum
typically pins a continuous limit between two adjacent samples, and the vertex with the pin
one sample along is another strict local optimum that can be better (planar2dof: the joint-1
torque pinned at samples 79-80 gives 2.5083895, at 78-79 2.5083415): the phase hops between
such vertices. When they hold at every instant (each sample interval's located maximum),
those vertices do not exist: dropping an interval's row only lets its peak rise to the
samples around it, and the re-solve walks back to the vertex it left (planar2dof, ur5-light:
every hop from a vertex returned there; the one that improved started where SLSQP's reach had
stopped it). The phase then restarts SLSQP from its own result instead, for as long as a
solve was stopped by its reach (``hop_reach``) and improved. Every candidate of this phase is
judged exactly by the `Judge` and kept only when it improves.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from jerkplan.bound.program import ConvexProgram
from jerkplan.bound.rows import scaled
from jerkplan.limits import FEASIBILITY_TOLERANCE
from jerkplan.local.judge import BudgetSpentError, Judge
from jerkplan.local.outcome import PolishSettings
from jerkplan.problem.model import FloatArray
from jerkplan.trajectory.objectives import segment_peak_jerk

_ACTIVE = 1e-6
"""A dynamic row within this (normalised) of its limit counts as active when hopping."""

_HOP_GAIN = 1e-10
"""Relative gain a hop must make: less is the same vertex again, to round-off."""

_FLAT = 1
"""SLSQP stops after this many iterations in a row at round-off (`_StallWatch`): its own test
with the rows met within `FEASIBILITY_TOLERANCE` instead of a violation sum below ``ftol``."""

_SAME_RELAXED = 1e-8
"""Relaxed points of two hops over one row this close (a fraction of the search box's width
per variable) are one point, to SLSQP's convergence (ur5-light: 3e-10 apart)."""


def local_phase(
    program: ConvexProgram,
    judge: Judge,
    x: FloatArray,
    f: float,
    settings: PolishSettings,
) -> tuple[FloatArray, float, bool, int, int]:
    """SQP from the SLP's point, then vertex hops (``grid``) or restarts (every instant).

    With the torque and base limits held at grid samples only, the optimum usually pins the
    continuous limit with two adjacent samples, a strict vertex (as many active rows as
    variables, positive multipliers) the SLP stops at correctly. The neighbouring vertices,
    the pin moved one sample along, are local optima too and can be better. A hop drops one
    active dynamic row, re-solves (the peak slides off that sample and another row becomes
    active), then restores the row and re-solves from there; the result is kept only when
    the exact evaluation improves and meets every limit.

    At every instant (every rule but `Grid`) the hops are replaced by restarts (module
    docstring): SLSQP again from its result while the last solve moved ``x`` by the whole
    reach (``hop_reach``, in some variable) and improved it, at most ``max_hops`` times.

    Returns:
        ``(x, f, sqp_improved, hops, restarts)``; when the judge's budget runs out, those
        reached.
    """
    step, max_iterations, reach = settings.step, settings.sqp_iterations, settings.hop_reach

    def better(candidate: FloatArray | None, gain: float) -> float | None:
        """Exact objective of a candidate that meets every limit and gains ``gain`` relative."""
        if candidate is None:
            return None
        objective, feasible = judge(candidate[None, :])
        value = float(objective[0])
        return value if feasible[0] and value < f - gain * max(1.0, abs(f)) else None

    sqp_improved = False
    hops = restarts = 0
    at_every_instant = judge.limit_set.rule.between_samples
    # per dropped row, the relaxed point its last hop re-solved from (see `_seen`)
    tried: dict[int, FloatArray] = {}
    width = np.maximum(program.upper - program.lower, 1e-12)
    try:
        start = x
        candidate = _sqp_phase(program, judge, x, step, max_iterations, reach)
        value = better(candidate, 0.0)
        if candidate is not None and value is not None:
            x, f = candidate, value
            sqp_improved = True
            judge.improved(f)
            while at_every_instant and restarts < settings.max_hops and _at_reach(start, x, reach):
                start = x
                candidate = _sqp_phase(program, judge, x, step, max_iterations, reach)
                value = better(candidate, _HOP_GAIN)
                if candidate is None or value is None:
                    break
                x, f = candidate, value
                restarts += 1
                judge.improved(f)
        while not at_every_instant and hops < settings.max_hops:
            g = judge.constraints(x[None, :])[0]
            # a row restating another (the same instant, counted in two sample intervals) is
            # never worth dropping: the other holds the same limit there
            g = np.where(judge.repeated(x), -np.inf, g)
            order = np.argsort(-g)
            moved = False
            for k in order[g[order] >= -_ACTIVE]:
                relaxed = _sqp_phase(program, judge, x, step, max_iterations, reach, int(k))
                if relaxed is None:
                    continue
                if _seen(tried.get(int(k)), relaxed, width):
                    continue  # the re-solve from there was judged already: no gain
                tried[int(k)] = relaxed
                candidate = _sqp_phase(program, judge, relaxed, step, max_iterations, reach)
                value = better(candidate, _HOP_GAIN)
                if candidate is not None and value is not None:
                    x, f = candidate, value
                    moved = True
                    judge.improved(f)
                    break
            if not moved:
                break
            hops += 1
    except BudgetSpentError:  # the budget ran out: the best judged so far stands
        pass
    return x, f, sqp_improved, hops, restarts


_AT_REACH = 1.0 - 1e-9
"""A solve whose step is this fraction of the reach or more (in some variable) was stopped by
the reach, not at an optimum."""


def _at_reach(start: FloatArray, x: FloatArray, reach: float) -> bool:
    """Whether SLSQP from ``start`` to ``x`` (both (D,)) moved a variable by the whole reach."""
    return bool(np.abs(x - start).max() >= _AT_REACH * reach)


def _seen(earlier: FloatArray | None, relaxed: FloatArray, width: FloatArray) -> bool:
    """Whether a hop's relaxed point is the one an earlier hop over the same row reached.

    The re-solve from it (deterministic, and continuous in its start) would return what the
    earlier one returned, and that was judged then: accepted, so the incumbent is at least
    as good, or rejected against an incumbent no better than today's. ``earlier`` and
    ``relaxed``: knots (D,); the same within `_SAME_RELAXED` of the search box ``width`` (D,).
    """
    return earlier is not None and bool(np.all(np.abs(relaxed - earlier) <= _SAME_RELAXED * width))


class _StallWatch:
    """Stops SLSQP once it only moves at round-off: its objective flat and its rows met.

    At a vertex where located peaks meet (ur5-light: two base-moment peaks and the attitude
    at the end), SLSQP's quadratic subproblem is solved to ~1e-10 (normalised) only, so its
    own test (the sum of the rows' violations below ``ftol`` = 1e-12) never passes there: it
    keeps stepping by ~1e-9, its objective changing in the 15th digit, and its line search
    backs off to round-off (today's main: 90 trial points in 19 iterations of one re-solve;
    one trial point an iteration on the grid's vertices). After `_FLAT` iterations in a row
    that changed the objective by at most ``ftol`` relative, at an iterate whose nonlinear
    rows are met within `FEASIBILITY_TOLERANCE`, `iterated` stops SLSQP there; the caller
    judges that iterate exactly, as any other.
    """

    def __init__(self, objective: Callable[[FloatArray], float], ftol: float) -> None:
        self.objective = objective
        self.ftol = ftol
        self.previous: float | None = None
        self.violation = np.inf
        self.flat = 0
        self.stopped_at: FloatArray | None = None

    def trial(self, rows: FloatArray) -> None:
        """SLSQP evaluated its nonlinear rows ``rows >= 0`` (C,) at a trial point."""
        self.violation = float(max(0.0, -rows.min())) if rows.size else 0.0

    def iterated(self, z: FloatArray) -> None:
        """SLSQP's callback after each iteration, at its iterate ``z`` (the last trial point);
        raises StopIteration to stop it, keeping ``z`` in `stopped_at`."""
        f = self.objective(z)
        flat = self.previous is not None and abs(f - self.previous) <= self.ftol * max(1.0, abs(f))
        self.previous = f
        self.flat = self.flat + 1 if flat and self.violation <= FEASIBILITY_TOLERANCE else 0
        if self.flat >= _FLAT:
            self.stopped_at = np.array(z, dtype=np.float64)
            raise StopIteration


def watched_slsqp(
    fun: Callable[[FloatArray], tuple[float, FloatArray]],
    z0: FloatArray,
    bounds: list[tuple[float | None, float | None]],
    constraints: list[dict[str, Any]],
    watch: _StallWatch,
    options: dict[str, Any],
) -> FloatArray:
    """SLSQP from ``z0`` (objective with its gradient): its last iterate, (D,).

    ``watch.iterated`` is its callback; where the watch stops it, the iterate it stopped at
    (scipy 1.17 returns it; 1.16 and older let the callback's StopIteration through).
    """
    try:
        result = minimize(
            fun,
            z0,
            jac=True,
            method="SLSQP",
            bounds=bounds,
            constraints=constraints,
            callback=watch.iterated,
            options=options,
        )
    except StopIteration:
        assert watch.stopped_at is not None
        return watch.stopped_at
    return np.asarray(result.x, dtype=np.float64)


def _sqp_phase(
    program: ConvexProgram,
    judge: Judge,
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
    estimate; the caller judges exactly), less the ``dropped`` one. Their values and Jacobian
    come from the judge (`LimitSet.constraints`, `LimitSet.linearise`: ONE vectorised call on
    ``x, x +- h e_d``), only where SLSQP asks for it.

    Returns:
        SLSQP's final knots (to be judged exactly by the caller), or None when it failed.
    """
    problem = program.problem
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
    A_lin, b_lin = scaled(np.concatenate(rows), np.concatenate(rhs))

    # dynamic rows that can bind in the box (first- and second-order reach from x)
    lin = judge.linearise(x, step)
    g0, jacobian, curvature = lin.values, lin.jacobian, lin.curvature
    rows_kept = g0 + np.abs(jacobian).sum(axis=1) * reach + curvature.sum(axis=1) * reach**2
    kept = rows_kept >= -_ACTIVE
    if dropped is not None:
        kept[dropped] = False

    def dynamic_value(z: FloatArray) -> FloatArray:
        return np.asarray(judge.constraints(z[None, :D])[0, kept])

    def dynamic_jacobian(z: FloatArray) -> FloatArray:
        return np.asarray(judge.linearise(z[:D], step).jacobian[kept])  # (C, D)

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
        rows = np.concatenate(parts)
        watch.trial(rows)
        return rows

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

    ftol = 1e-12
    watch = _StallWatch(lambda z: fun(z)[0], ftol)
    bounds: list[tuple[float | None, float | None]] = [
        (float(lo), float(hi)) for lo, hi in zip(lower, upper, strict=True)
    ]
    bounds += [(0.0, None)] * n_s
    constraints = [
        {"type": "ineq", "fun": lambda z: b_lin - A_lin @ z, "jac": lambda z: -A_lin},
        {"type": "ineq", "fun": nonlinear, "jac": nonlinear_jac},
    ]
    try:
        # SLSQP's least-squares steps call BLAS: with many rows a multi-threaded BLAS changes
        # the last digits, and the same seed must give the same bytes on any machine
        with threadpool_limits(limits=1):
            z = watched_slsqp(
                fun, z0, bounds, constraints, watch, {"maxiter": max_iterations, "ftol": ftol}
            )
    except (ValueError, np.linalg.LinAlgError):  # pragma: no cover - solver failure
        return None
    if not np.all(np.isfinite(z)):
        return None
    return np.clip(z[:D], program.lower, program.upper)
