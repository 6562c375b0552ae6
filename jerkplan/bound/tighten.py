"""Shrinking a box of knots to the part that can hold a trajectory better than the incumbent.

Optimality-based bound tightening: the least and greatest value of linear forms of the
knots (each knot parameter, or the joint angles, rates and accelerations at a sample) over
the LP relaxation (the kinematic limit rows of every few grid samples, extra rows valid over
the box, the box, the jerk epigraph at the quartics' ends and every few samples of the
quintic, and ``objective <= incumbent``). Every knot vector of the
box that meets the limits and does at least as well as the incumbent gives forms within
those extremes, so a branch and bound that keeps to them misses nothing. One HiGHS model
per call, re-solved from its basis by the primal simplex for each form. Only the LP objectives
(``segment-peak-sum``, ``peak``) are tightened this way.
"""

from __future__ import annotations

import numpy as np

from jerkplan.bound.incremental import IncrementalLP
from jerkplan.bound.program import ConvexProgram
from jerkplan.bound.rows import scaled
from jerkplan.problem.model import FloatArray

SLACK = 1e-7
"""Widening of every extreme, relative to the form's range over the box (and at least this
much in its units), so that HiGHS's tolerances never cut a feasible knot vector."""


JERK_STRIDE = 5
"""The quintic's jerk enters at every this many grid samples (and its end)."""


class Tightener:
    """The LP relaxation of one problem that shrinks boxes (module docstring)."""

    def __init__(self, program: ConvexProgram) -> None:
        self.program = program
        spline = program.spline
        S, n = spline.n_segments, spline.n_joints
        self.per_segment = program.kind == "segment-peak-sum"
        self.n_s = S if self.per_segment else 1
        # jerk is linear in t on a quartic (its ends are exact), a parabola on the quintic
        grid = spline.normalised_grid
        quintic = np.union1d(grid[::JERK_STRIDE], [1.0])
        times = [np.array([0.0, 1.0])] * (S - 1) + [quintic]
        segment = np.concatenate([np.full(t.size * n, i) for i, t in enumerate(times)])
        joint = np.concatenate([np.repeat(np.arange(n), t.size) for t in times])
        t = np.concatenate([np.tile(t, n) for t in times])
        self.jerk_A, self.jerk_b = program.jerk.epigraph_rows(
            segment.astype(np.int64), joint.astype(np.int64), t, self.n_s
        )
        # the limit rows of every few samples: fewer rows, a weaker (still valid) relaxation
        keep = program.limit_first
        self.limit_A, self.limit_b = program.limit_A[keep], program.limit_b[keep]

    def _model(
        self,
        lo: FloatArray,
        hi: FloatArray,
        incumbent: float,
        extra: tuple[FloatArray, FloatArray] | None,
    ) -> IncrementalLP:
        p = self.program
        D = p.dimension
        A = np.concatenate([self.limit_A, p.cuts.cut_A])
        b = np.concatenate([self.limit_b, p.cuts.cut_b])
        if extra is not None:
            A, b = np.concatenate([A, extra[0]]), np.concatenate([b, extra[1]])
        A, b = scaled(A, b)
        total = np.concatenate([np.zeros(D), np.ones(self.n_s)])[None, :]
        rows = np.concatenate(
            [np.hstack([A, np.zeros((A.shape[0], self.n_s))]), self.jerk_A, total]
        )
        rhs = np.concatenate([b, self.jerk_b, [incumbent * (1.0 + 1e-9)]])
        lower = np.concatenate([lo, np.zeros(self.n_s)])
        upper = np.concatenate([hi, np.full(self.n_s, np.inf)])
        # one model, many costs: each optimum's basis is primal feasible for the next cost
        model = IncrementalLP(np.zeros(D + self.n_s), lower, upper, primal=True)
        model.add_rows(rows, rhs)
        return model

    def extremes(
        self,
        lo: FloatArray,
        hi: FloatArray,
        incumbent: float,
        forms: FloatArray,
        extra: tuple[FloatArray, FloatArray] | None = None,
    ) -> tuple[FloatArray, FloatArray] | None:
        """Least and greatest ``forms @ x`` over the relaxation, or None when it is empty.

        Args:
            lo, hi: the box, shape (D,) each.
            incumbent: an objective value met by a feasible trajectory (rad/s^3).
            forms: shape (F, D), the linear forms.
            extra: more rows ``A @ x <= b`` valid over the box, shapes (E, D), (E,).

        Returns:
            shapes (F,), (F,): each form's extremes, widened by `SLACK` (and never beyond
            its range over the box).
        """
        model = self._model(lo, hi, incumbent, extra)
        centre, radius = forms @ (0.5 * (lo + hi)), np.abs(forms) @ (0.5 * (hi - lo))
        least, greatest = centre - radius, centre + radius
        cost = np.zeros(self.program.dimension + self.n_s)
        for f, form in enumerate(forms):
            for sign in (1.0, -1.0):
                cost[: form.size] = sign * form
                model.change_cost(cost)
                result = model.solve()
                if result.status == "infeasible":
                    return None
                if result.status != "optimal" or result.value is None:
                    continue
                value = sign * result.value
                pad = SLACK * max(2.0 * radius[f], 1.0)
                if sign > 0:
                    least[f] = max(least[f], value - pad)
                else:
                    greatest[f] = min(greatest[f], value + pad)
        return least, greatest

    def box(
        self,
        lo: FloatArray,
        hi: FloatArray,
        incumbent: float,
        extra: tuple[FloatArray, FloatArray] | None = None,
    ) -> tuple[FloatArray, FloatArray] | None:
        """The tightened box, or None when no knot vector of the box can beat ``incumbent``."""
        found = self.extremes(lo, hi, incumbent, np.eye(self.program.dimension), extra)
        if found is None:
            return None
        return np.maximum(lo, found[0]), np.minimum(hi, found[1])
