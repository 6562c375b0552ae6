"""An independent kinematic LP (scipy linprog, HiGHS), to cross-check `kinematic_bound`.

Variables ``(x, s)``: ``x`` the D knot parameters, ``s`` one epigraph variable per segment
(``segment-peak-sum``) or one in all (``peak``). Jerk is ``p0 + p1 t + p2 t^2`` per segment and
joint, affine in ``x`` (`KnotSpline.jerk_polynomial_map`): on the quartics ``p2 = 0`` so the
ends ``t = 0, 1`` are exact; on the quintic the parabola's vertex is added by cutting planes
until the exact peak exceeds ``s`` by < 1e-10 relative. Position, velocity and acceleration
limits are rows at every grid sample (`KnotSpline.sample_map`), and, since they hold at every
instant, rows at the extremes between samples found by `numpy.polynomial` root finding at each
round's solution (affine rows built by `KnotSpline.evaluate` on unit vectors, not jerkplan's
cut code); the search box bounds ``x``. Every LP of the loop is a relaxation, so its value is
a lower bound at every round.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as npoly
from scipy.optimize import linprog

from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values

MAX_ROUNDS = 300
TOLERANCE = 1e-10
LIMIT_TOLERANCE = 1e-9
"""A q, v or a extreme this far (relative) over its bound gets a cut: the feasibility rule's
1e-9; tighter, the LP's own 1e-10 feasibility tolerance makes the cuts tail."""


def _affine_at(problem: Problem, time: float, order: int) -> tuple[FloatArray, FloatArray]:
    """Derivative ``order`` at ``time`` as rows (n, D) and offset (n,), by evaluation."""
    spline = problem.spline
    D = spline.dimension
    base = spline.evaluate(np.zeros(D), np.array([time]), order)[0]
    rows = np.stack(
        [spline.evaluate(np.eye(D)[d], np.array([time]), order)[0] - base for d in range(D)],
        axis=1,
    )
    return rows, base


def _limit_cuts(problem: Problem, x: FloatArray) -> tuple[list[FloatArray], list[float]]:
    """Rows (D,) and right-hand sides of every q, v, a bound broken between samples at ``x``."""
    spline = problem.spline
    coefficients = spline.coefficients(x[None, :])[0]  # (S, n, 6), normalised time
    rows: list[FloatArray] = []
    rhs: list[float] = []
    for order, bounds in enumerate((problem.limits.q, problem.limits.v, problem.limits.a)):
        for i in range(spline.n_segments):
            T = spline.durations[i]
            for j in range(spline.n_joints):
                poly = coefficients[i, j]
                for _ in range(order):
                    poly = npoly.polyder(poly)
                slope = npoly.polyder(poly)
                # a leading coefficient that is round-off (a quartic's c5, ...) wrecks the
                # companion matrix: drop it
                slope = npoly.polytrim(slope, 1e-12 * float(np.abs(slope).max(initial=1e-300)))
                roots = npoly.polyroots(slope) if slope.size > 1 else np.empty(0)
                real = roots[np.abs(roots.imag) < 1e-9].real
                for t in real[(real > 1e-9) & (real < 1 - 1e-9)]:
                    value = float(npoly.polyval(t, poly)) / T**order
                    for sign, bound in ((1.0, bounds.upper[j]), (-1.0, bounds.lower[j])):
                        if np.isfinite(bound) and sign * (value - bound) > LIMIT_TOLERANCE * max(
                            1.0, abs(bound)
                        ):
                            # just inside the segment: evaluate gives a knot to the next one
                            row, offset = _affine_at(problem, spline.knot_times[i] + T * t, order)
                            rows.append(sign * row[j])
                            rhs.append(sign * (bound - offset[j]))
    return rows, rhs


@dataclass(frozen=True)
class OwnBound:
    """status: "optimal" or the solver's message; value: LP optimum; x: shape (D,)."""

    status: str
    value: float | None
    x: FloatArray | None


def own_kinematic_lp(problem: Problem) -> OwnBound:
    """Minimise the (piecewise-linear) objective over the kinematic limits and the box."""
    kind = problem.objective
    if kind not in ("segment-peak-sum", "peak"):
        return OwnBound(f"unsupported objective {kind}", None, None)
    spline = problem.spline
    D, S, n = spline.dimension, spline.n_segments, spline.n_joints
    jm, jo = spline.jerk_polynomial_map()
    jm = jm.reshape(D, S, n, 3)
    jo = jo.reshape(S, n, 3)
    n_s = S if kind == "segment-peak-sum" else 1
    rows: list[FloatArray] = []
    rhs: list[float] = []

    def add_cut(segment: int, joint: int, t: float) -> None:
        basis = np.array([1.0, t, t * t])
        a = jm[:, segment, joint] @ basis  # (D,)
        c = float(jo[segment, joint] @ basis)
        e = np.zeros(n_s)
        e[segment if n_s > 1 else 0] = -1.0
        for sign in (1.0, -1.0):
            rows.append(np.concatenate([sign * a, e]))
            rhs.append(-sign * c)

    for i in range(S):
        for j in range(n):
            add_cut(i, j, 0.0)
            add_cut(i, j, 1.0)
    sm, so = spline.sample_map()
    sm = sm.reshape(D, 4, -1, n)
    so = so.reshape(4, -1, n)
    limit_rows: list[FloatArray] = []
    limit_rhs: list[FloatArray] = []
    for order, bounds in enumerate((problem.limits.q, problem.limits.v, problem.limits.a)):
        A = np.moveaxis(sm[:, order], 0, -1).reshape(-1, D)
        c = so[order].reshape(-1)
        hi = np.tile(bounds.upper, sm.shape[2])
        lo = np.tile(bounds.lower, sm.shape[2])
        live = np.any(A != 0.0, axis=1)
        for sign, bound in ((1.0, hi), (-1.0, lo)):
            keep = live & np.isfinite(bound)
            limit_rows.append(np.hstack([sign * A[keep], np.zeros((int(keep.sum()), n_s))]))
            limit_rhs.append(sign * (bound[keep] - c[keep]))
    L = np.vstack(limit_rows)
    Lb = np.concatenate(limit_rhs)
    scale = np.maximum(np.abs(L).max(axis=1), 1e-300)
    L, Lb = L / scale[:, None], Lb / scale
    cost = np.concatenate([np.zeros(D), np.ones(n_s)])
    corners = zip(problem.search_lower, problem.search_upper, strict=True)
    box: list[tuple[float, float | None]] = [(float(lo), float(hi)) for lo, hi in corners]
    box += [(0.0, None)] * n_s
    for _ in range(MAX_ROUNDS):
        result = linprog(
            cost,
            A_ub=np.vstack([np.array(rows), L]),
            b_ub=np.concatenate([np.array(rhs), Lb]),
            bounds=box,
            method="highs",
            # the default 1e-7 would leave limit cuts broken by that much, round after round
            options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
        )
        if result.status != 0:
            return OwnBound(str(result.message), None, None)
        x = np.asarray(result.x[:D], dtype=np.float64)
        s = result.x[D:]
        value = float(result.fun)
        exact = float(objective_values(spline, x[None, :], kind)[0])
        cut_rows, cut_rhs = _limit_cuts(problem, x)
        if cut_rows:
            cut = np.hstack([np.array(cut_rows), np.zeros((len(cut_rows), n_s))])
            cut_scale = np.maximum(np.abs(cut).max(axis=1), 1e-300)
            L = np.vstack([L, cut / cut_scale[:, None]])
            Lb = np.concatenate([Lb, np.array(cut_rhs) / cut_scale])
            continue
        if exact <= value * (1.0 + TOLERANCE) + 1e-12:
            return OwnBound("optimal", value, x)
        # cut the quintic (last segment) at each joint's jerk-parabola vertex
        p = (x @ jm.reshape(D, -1)).reshape(S, n, 3) + jo
        added = False
        for j in range(n):
            p0, p1, p2 = p[S - 1, j]
            if p2 != 0.0:
                t = -p1 / (2.0 * p2)
                if 0.0 < t < 1.0:
                    peak = abs(p0 + p1 * t + p2 * t * t)
                    if peak > s[-1 if n_s == 1 else S - 1] * (1.0 + TOLERANCE):
                        add_cut(S - 1, j, float(t))
                        added = True
        if not added:
            return OwnBound("optimal", value, x)
    return OwnBound(f"cut rounds exhausted (exact {exact:.10g})", value, x)
