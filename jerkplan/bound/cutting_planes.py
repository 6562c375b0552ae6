"""The LP objectives (``segment-peak-sum``, ``peak``) solved exactly by cutting planes.

The programme is linear in ``(x, s)``: ``x`` the knots (D,), ``s`` the epigraph variables
(S, one per segment, for ``segment-peak-sum``; one in all for ``peak``), rad/s^3, with
``-s <= jerk_ij(t) <= s``. On a quartic segment jerk is linear in ``t``, so ``t = 0`` and
``t = 1`` are exact. On the quintic the jerk is a parabola in ``t``; its peak over ``[0, 1]``
is convex in ``x`` but semi-infinite, so it is enforced by cutting planes at the exact
maximiser (the parabola's vertex) until the exact peak of the solution exceeds ``s`` by less
than `CUT_TOLERANCE` relative. The affine limits between samples are cut the same way
(`LimitCuts`). Every LP of that loop is a relaxation of the exact one, so its value is a
lower bound at every step. All the LPs are one warm-started HiGHS model (`IncrementalLP`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jerkplan.bound.cut_times import MAX_CUT_ROUNDS, bracket_fill
from jerkplan.bound.incremental import IncrementalLP
from jerkplan.bound.jerk_rows import JerkMap
from jerkplan.bound.limit_cuts import LimitCuts
from jerkplan.bound.rows import scaled
from jerkplan.bound.solution import ProgramSolution
from jerkplan.problem.model import FloatArray
from jerkplan.trajectory.objectives import ObjectiveKind, objective_values, segment_peak_jerk
from jerkplan.trajectory.spline import KnotSpline

CUT_TOLERANCE = 1e-10
"""Relative excess of the exact peak over its epigraph variable at which the cuts stop."""

_LAZY_MARGIN = 1e-10
"""A waiting row is added when a solution breaks it by more than this (scaled row, as
HiGHS's feasibility tolerance)."""

_VERTEX_RESOLUTION = 1e-7
"""A vertex this close to an existing cut time is already cut (error <= |p2| 1e-14)."""


class CuttingPlaneLP:
    """One LP solve of the kinematic programme by cutting planes, in one warm-started model.

    Rows ``A x <= b`` (R, D) enter lazily: the model starts from those marked ``first``
    (R,); a row another solve's point breaks by more than HiGHS's feasibility tolerance is
    added and the LP re-solved, before any cut is looked for. The LP ends with every row
    met to that tolerance and optimal over a subset of them, so it is the optimum over
    all of them. Then the jerk epigraph cuts and the limit cuts, each round re-solved from
    the last basis, until no cut is needed.

    Args:
        spline: the problem's spline.
        kind: ``segment-peak-sum`` or ``peak``.
        jerk: the spline's jerk map.
        cuts: the programme's limit cuts (grown by this solve).
        A, b, first: the rows, shapes (R, D), (R,), (R,).
        lo, hi: the box of ``x``, shape (D,) each.

    Attributes:
        model: the LP over ``(x, s)``; its rows are those the solve ended with.
    """

    def __init__(
        self,
        spline: KnotSpline,
        kind: ObjectiveKind,
        jerk: JerkMap,
        cuts: LimitCuts,
        A: FloatArray,
        b: FloatArray,
        lo: FloatArray,
        hi: FloatArray,
        first: NDArray[np.bool_],
    ) -> None:
        self.spline = spline
        self.kind = kind
        self.jerk = jerk
        self.cuts = cuts
        S, D = spline.n_segments, spline.dimension
        self.per_segment = kind == "segment-peak-sum"
        self.n_s = S if self.per_segment else 1
        n_s = self.n_s
        cost = np.concatenate([np.zeros(D), np.ones(n_s)])
        self.model = IncrementalLP(
            cost, np.concatenate([lo, np.zeros(n_s)]), np.concatenate([hi, np.full(n_s, np.inf)])
        )
        self._A, self._b, self._first = A, b, first

    def solve(self) -> ProgramSolution:
        """The LP optimum, its value a certified lower bound (module docstring)."""
        spline, lp, n_s = self.spline, self.model, self.n_s
        S, n, D = spline.n_segments, spline.n_joints, spline.dimension
        A, b, first = self._A, self._b, self._first
        rows, rhs = scaled(np.hstack([A, np.zeros((A.shape[0], n_s))]), b)
        lp.add_rows(rows[first], rhs[first])
        waiting, waiting_rhs = rows[~first], rhs[~first]
        # jerk is linear in t on the quartic segments (both ends are exact), a parabola on
        # the last (quintic) one: start it with five times, the other sample times waiting
        # like the grid rows, then cut at its vertex
        grid = spline.normalised_grid
        held = np.isin(np.arange(grid.size), np.linspace(0, grid.size - 1, 5).round())
        ends = [(i, j, t) for i in range(S - 1) for j in range(n) for t in (0.0, 1.0)]
        last = [(S - 1, j, t) for j in range(n) for t in grid]
        start = np.array(ends + last, dtype=np.float64).reshape(-1, 3)
        jerk_rows, jerk_rhs = self.jerk.epigraph_rows(
            start[:, 0].astype(np.int64), start[:, 1].astype(np.int64), start[:, 2], n_s
        )
        jerk_first = np.tile(np.concatenate([np.ones(len(ends), bool), np.tile(held, n)]), 2)
        lp.add_rows(jerk_rows[jerk_first], jerk_rhs[jerk_first])
        waiting = np.concatenate([waiting, jerk_rows[~jerk_first]])
        waiting_rhs = np.concatenate([waiting_rhs, jerk_rhs[~jerk_first]])
        cut_times: dict[tuple[int, int], FloatArray] = {(S - 1, j): grid for j in range(n)}
        value = 0.0
        x = np.zeros(D)
        rounds = 0
        converged = False
        while rounds < MAX_CUT_ROUNDS:
            result = lp.solve()
            if result.status == "infeasible":
                return ProgramSolution("infeasible", None, None, None, f"HiGHS: {result.message}")
            if result.status != "optimal" or result.x is None or result.value is None:
                return ProgramSolution("unsupported", None, None, None, f"HiGHS: {result.message}")
            x = result.x[:D]
            if waiting_rhs.size:
                broken = waiting @ result.x - waiting_rhs > _LAZY_MARGIN
                if broken.any():
                    lp.add_rows(waiting[broken], waiting_rhs[broken])
                    waiting, waiting_rhs = waiting[~broken], waiting_rhs[~broken]
                    continue
            rounds += 1
            value = result.value
            added = self._add_jerk_cuts(x, result.x[D:], value, cut_times)
            added = self._add_limit_cuts(x) or added
            if not added:
                converged = True
                break
        if not converged:
            return ProgramSolution(
                "unsupported",
                x,
                None,
                None,
                f"cutting planes did not converge in {MAX_CUT_ROUNDS} rounds",
            )
        exact = float(objective_values(spline, x[None, :], self.kind)[0])
        bound = min(value, exact)
        if exact - bound > 1e-9 * max(1.0, abs(exact)):
            # the LP's value still bounds the programme from below (every cut is valid), but
            # its knots do not attain it: no certificate, a bound only
            return ProgramSolution(
                "unsupported",
                x,
                bound,
                exact,
                f"LP value {value:.12g} and exact objective {exact:.12g} of its knots disagree",
            )
        return ProgramSolution(
            "optimal", x, bound, exact, f"LP optimum after {rounds} cutting-plane round(s)"
        )

    def _add_jerk_cuts(
        self,
        x: FloatArray,
        s: FloatArray,
        value: float,
        cut_times: dict[tuple[int, int], FloatArray],
    ) -> bool:
        """Add the epigraph cuts of the peaks of ``x`` (D,) above ``s`` (n_s,); whether any.

        ``value`` is the LP's (rad/s^3); ``cut_times`` the cut times held per (segment,
        joint), updated.
        """
        S = self.spline.n_segments
        poly = self.spline.jerk_polynomials(x[None, :])[0]  # (S, n, 3)
        peaks = segment_peak_jerk(poly)  # (S, n)
        levels = s if self.per_segment else np.full(S, s[0])
        excess = peaks - levels[:, None]
        tolerance = CUT_TOLERANCE * max(value, 1e-300)
        cut_segment: list[int] = []
        cut_joint: list[int] = []
        cut_t: list[FloatArray] = []
        for i, j in zip(*np.nonzero(excess > tolerance), strict=True):
            # only the quintic's jerk has an interior peak; a quartic segment is exact
            p1, p2 = poly[i, j, 1], poly[i, j, 2]
            vertex = float(np.clip(-p1 / (2.0 * p2), 0.0, 1.0)) if p2 != 0.0 else 0.5
            known = cut_times.get((int(i), int(j)), np.array([0.0, 1.0]))
            if np.min(np.abs(known - vertex)) < _VERTEX_RESOLUTION:
                continue  # the cut is already there: what is left is LP round-off
            # The cut polyhedron misses the parabola's peak by |p2| gap^2 / 4 (gap: the
            # cut times bracketing it): fill the bracket at a quarter of the tolerance.
            spacing = np.sqrt(tolerance / max(abs(float(p2)), 1e-300))
            times = bracket_fill(known, vertex, float(spacing))
            if times.size == 0:
                continue
            cut_segment += [int(i)] * times.size
            cut_joint += [int(j)] * times.size
            cut_t.append(times)
            cut_times[(int(i), int(j))] = np.sort(np.concatenate([known, times]))
        if not cut_t:
            return False
        self.model.add_rows(
            *self.jerk.epigraph_rows(
                np.array(cut_segment),
                np.array(cut_joint),
                np.concatenate(cut_t),
                self.n_s,
                # HiGHS's tolerance at most half the cut tolerance on these rows
                unit=0.5 * max(value, 1e-300),
            )
        )
        return True

    def _add_limit_cuts(self, x: FloatArray) -> bool:
        """Add the limit cuts of ``x`` (`LimitCuts.new_cuts`) to the model; whether any.

        A row's unit is at most half its limit's scale, so that HiGHS's feasibility tolerance
        on it is at most half `LIMIT_CUT_TOLERANCE` in normalised excess.
        """
        new_A, new_b = self.cuts.new_cuts(x)
        if new_A.shape[0] == 0:
            return False
        unit = np.minimum(np.abs(new_A).max(axis=1), 0.5 * self.cuts.cut_scale[-new_A.shape[0] :])
        cut = np.hstack([new_A, np.zeros((new_A.shape[0], self.n_s))]) / unit[:, None]
        self.model.add_rows(cut, new_b / unit)
        return True
