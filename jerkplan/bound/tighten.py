"""Shrinking a box of knots to the part that can hold a trajectory better than the incumbent.

Optimality-based bound tightening: each knot parameter's least and greatest value over the
LP relaxation (the kinematic limit rows, extra rows, the box, the jerk epigraph at the grid
samples and ``objective <= incumbent``) is a new face of the box. Every knot vector of the
box that meets the limits and does at least as well as the incumbent lies in the new box,
so a branch and bound over it misses nothing. Only the LP objectives (``segment-peak-sum``,
``peak``) are tightened this way.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from jerkplan.bound.program import ConvexProgram
from jerkplan.bound.rows import LINPROG_OPTIONS, scaled
from jerkplan.problem.model import FloatArray

SLACK = 1e-7
"""Relative widening of every tightened face (of the box's width, and at least this much in
knot units), so that HiGHS's tolerances never cut a feasible knot vector."""


class Tightener:
    """The LP relaxation of one problem that shrinks boxes (module docstring)."""

    def __init__(self, program: ConvexProgram) -> None:
        self.program = program
        spline = program.spline
        S, Ns, n = spline.n_segments, spline.samples_per_segment, spline.n_joints
        self.per_segment = program.kind == "segment-peak-sum"
        self.n_s = S if self.per_segment else 1
        segment = np.repeat(np.arange(S), Ns * n).astype(np.int64)
        joint = np.tile(np.repeat(np.arange(n), Ns), S).astype(np.int64)
        t = np.tile(np.tile(spline.normalised_grid, n), S)
        self.jerk_A, self.jerk_b = program.jerk.epigraph_rows(segment, joint, t, self.n_s)

    def box(
        self,
        lo: FloatArray,
        hi: FloatArray,
        incumbent: float,
        extra: tuple[FloatArray, FloatArray] | None = None,
    ) -> tuple[FloatArray, FloatArray] | None:
        """The tightened box, or None when no knot vector of the box can beat ``incumbent``.

        Args:
            lo, hi: the box, shape (D,) each.
            incumbent: an objective value met by a feasible trajectory (rad/s^3).
            extra: more rows ``A @ x <= b`` valid over the box, shapes (E, D), (E,).
        """
        p = self.program
        D = p.dimension
        A = np.concatenate([p.limit_A, p.cuts.cut_A])
        b = np.concatenate([p.limit_b, p.cuts.cut_b])
        if extra is not None:
            A, b = np.concatenate([A, extra[0]]), np.concatenate([b, extra[1]])
        A, b = scaled(A, b)
        rows = np.concatenate([np.hstack([A, np.zeros((A.shape[0], self.n_s))]), self.jerk_A])
        rhs = np.concatenate([b, self.jerk_b])
        total = np.concatenate([np.zeros(D), np.ones(self.n_s)])[None, :]
        rows = np.concatenate([rows, total])
        rhs = np.concatenate([rhs, [incumbent * (1.0 + 1e-9)]])
        bounds = [(float(lo[d]), float(hi[d])) for d in range(D)] + [(0.0, None)] * self.n_s
        new_lo, new_hi = lo.copy(), hi.copy()
        for d in range(D):
            for sign in (1.0, -1.0):
                cost = np.zeros(D + self.n_s)
                cost[d] = sign
                result = linprog(
                    cost,
                    A_ub=rows,
                    b_ub=rhs,
                    bounds=bounds,
                    method="highs",
                    options=LINPROG_OPTIONS,
                )
                if result.status == 2:
                    return None
                if result.status != 0:
                    continue
                value = float(result.x[d])
                pad = SLACK * max(hi[d] - lo[d], 1.0)
                if sign > 0:
                    new_lo[d] = max(lo[d], value - pad)
                else:
                    new_hi[d] = min(hi[d], value + pad)
            bounds[d] = (float(new_lo[d]), float(new_hi[d]))
        return new_lo, new_hi
