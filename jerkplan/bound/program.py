"""The kinematic problem as a convex programme in the knot parameters.

Everything kinematic is affine in the decision vector ``x`` (shape (D,), layout of
`jerkplan.trajectory.spline`): the jerk polynomials of every segment and the position,
velocity and acceleration at every grid sample. So:

- ``segment-peak-sum`` and ``peak`` are linear programmes in ``(x, s)`` with the epigraph
  variables ``s`` (one per segment, or one in all) and ``-s <= jerk_ij(t) <= s``. On a quartic
  segment jerk is linear in ``t``, so ``t = 0`` and ``t = 1`` are exact. On the quintic the
  jerk is a parabola in ``t``; its peak over ``[0, 1]`` is convex in ``x`` but semi-infinite,
  so it is enforced by cutting planes at the exact maximiser (the parabola's vertex) until the
  exact peak of the solution exceeds ``s`` by less than `CUT_TOLERANCE` relative. Every LP of
  that loop is a relaxation of the exact one, so its value is a lower bound at every step.
- ``squared-integral`` is a convex quadratic programme with the closed-form Hessian
  ``sum_i T_i integral_0^1 (p0 + p1 t + p2 t^2)^2 dt``; it is solved by HiGHS's QP solver
  (`highspy`) and certified by the Frank-Wolfe bound
  ``f(x) + min over the feasible set of grad f(x) . (z - x)`` (an LP), which is a lower bound
  of a convex ``f`` from any ``x``.

The limits are the affine ones of `jerkplan.limits` (each `Limit.affine_rows`), on the grid
(`KnotSpline.sample_times`, both ends of every segment), and
the search box of the problem is a variable bound: the programme is the problem as posed, box
included. `ConvexProgram` also takes extra linear rows and a tighter box, which is how the
polish adds linearised torque and base limits and its trust region.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linprog

from jerkplan.bound.incremental import IncrementalLP
from jerkplan.limits import LimitSet
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.extremes import sampled_bounds, segment_extremes
from jerkplan.trajectory.objectives import objective_values, segment_peak_jerk

CUT_TOLERANCE = 1e-10
"""Relative excess of the exact peak over its epigraph variable at which the cuts stop."""

LIMIT_CUT_TOLERANCE = 1e-10
"""Normalised excess of an exact q, v, a or jerk extreme over its bound at which the cuts
stop: a tenth of `jerkplan.limits.FEASIBILITY_TOLERANCE`."""

_LIMIT_CLUSTER = np.array([0.0, -1e-2, 1e-2])
"""Offsets (normalised time) of the limit cuts added around a violated extreme (the QP's)."""

_FILL_ROWS = 48
"""Most rows added in one round between the row times that bracket a violated extreme."""

_TIME_RESOLUTION = 1e-12
"""A cut time this close (normalised) to a row time already held adds nothing; a violated
extreme this close to one is the LP's round-off, not a missing row."""

MAX_CUT_ROUNDS = 60
"""Cutting-plane rounds before giving up (convergence takes a handful in practice)."""

QP_TOLERANCE = 1e-6
"""Largest relative Frank-Wolfe gap accepted for a squared-integral optimum."""

_HIGHS_OPTIONS: dict[str, float | bool] = {
    "primal_feasibility_tolerance": 1e-10,
    "dual_feasibility_tolerance": 1e-10,
    "presolve": True,
}

_VERTEX_RESOLUTION = 1e-7
"""A vertex this close to an existing cut time is already cut (error <= |p2| 1e-14)."""

_CLUSTER = np.array([0.0, -1e-2, 1e-2, -1e-3, 1e-3, -1e-4, 1e-4, -1e-5, 1e-5, -1e-6, 1e-6])
"""Offsets of the cut times added around a violated vertex, normalised time."""

SolveStatus = Literal["optimal", "infeasible", "unsupported"]


@dataclass(frozen=True)
class ProgramSolution:
    """Outcome of one convex solve.

    Attributes:
        status: "optimal", "infeasible", or "unsupported" (solver failure or no QP solver).
        x: shape (D,), the minimiser, or None.
        value: the certified lower bound of the programme (objective unit), or None.
        objective: exact objective of ``x`` (`objective_values`), or None.
        message: what happened, for a person.
    """

    status: SolveStatus
    x: FloatArray | None
    value: float | None
    objective: float | None
    message: str


def _scaled(A: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Rows divided by their largest coefficient magnitude (rows of zeros left alone)."""
    scale = np.abs(A).max(axis=1)
    scale = np.where(scale > 0.0, scale, 1.0)
    return A / scale[:, None], b / scale


class ConvexProgram:
    """The kinematic programme of one problem, built once.

    Attributes:
        problem: the problem.
        dimension: D.
        lower, upper: the search box, shape (D,).
        limit_set: the problem's limits; its affine ones are this programme's rows.
        families: the kinds of the affine limits that are set, in `LIMIT_KINDS` order.
        limit_A, limit_b: their rows ``limit_A @ x <= limit_b``, shape (R, D), (R,), in the
            units of each limit (rad, rad/s, rad/s^2), from `Limit.affine_rows`.
        limit_family: shape (R,), index into ``families`` of each row.
        cut_A, cut_b: the cutting planes found so far at exact extremes between samples
            (`limit_cuts`), shape (E, D), (E,); every solve holds them too.
        constant_violation: kinds whose limit is broken by a sample that does not depend on
            ``x`` at all (the start or goal state itself), in ``families`` order.
    """

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        spline = problem.spline
        self.spline = spline
        self.kind = problem.objective
        self.dimension = spline.dimension
        self.lower = np.asarray(problem.search_lower, dtype=np.float64)
        self.upper = np.asarray(problem.search_upper, dtype=np.float64)
        S, n = spline.n_segments, spline.n_joints
        matrix, offset = spline.jerk_polynomial_map()
        self.jerk_matrix = matrix.reshape(self.dimension, S, n, 3)
        self.jerk_offset = offset.reshape(S, n, 3)
        # the polish judges feasibility: only peaks that can come near a limit matter
        self.limit_set = LimitSet(problem, every_peak=False)
        self._build_limit_rows()
        self.cut_A = np.zeros((0, self.dimension))
        self.cut_b = np.zeros(0)
        self.last_lp: IncrementalLP | None = None
        # row times held per (affine limit, segment, side): the samples, then the cuts
        self._cut_times: dict[tuple[int, int, int], FloatArray] = {}

    # -- kinematic limit rows ---------------------------------------------------------------

    def _build_limit_rows(self) -> None:
        """The rows of every affine limit (`LimitSet.affine`), less those no ``x`` moves."""
        rows: list[FloatArray] = []
        rhs: list[FloatArray] = []
        family: list[FloatArray] = []
        broken: list[str] = []
        for index, limit in enumerate(self.limit_set.affine):
            A, b = limit.affine_rows(self.spline)
            constant = ~np.any(A != 0.0, axis=1)
            # a sample fixed by the start or goal state: met or broken whatever x is
            if np.any(constant & (b < -1e-9 * np.maximum(1.0, np.abs(b)))):
                broken.append(limit.kind)
            rows.append(A[~constant])
            rhs.append(b[~constant])
            family.append(np.full(int((~constant).sum()), index))
        self.families = tuple(limit.kind for limit in self.limit_set.affine)
        self.limit_A = np.concatenate(rows) if rows else np.zeros((0, self.dimension))
        self.limit_b = np.concatenate(rhs) if rhs else np.zeros(0)
        self.limit_family = (
            np.concatenate(family).astype(np.int64) if family else np.zeros(0, dtype=np.int64)
        )
        self.constant_violation = tuple(broken)

    def limit_cuts(self, x: FloatArray, *, fill: bool = True) -> tuple[FloatArray, FloatArray]:
        """Cutting planes of the affine limits that ``x`` (shape (D,)) breaks between samples.

        For every limit, segment, joint and side whose exact extreme (`segment_extremes`)
        exceeds the bound by more than `LIMIT_CUT_TOLERANCE` (normalised), the rows of that
        side at the extreme's time and at more times around it (`Limit.point_rows`). Each
        row is the bound at one instant, so it holds for every feasible trajectory: the rows
        are kept for the programme's later solves (``cut_A``, ``cut_b``; ``limit_A`` stays
        the grid rows).

        The times around the extreme (``fill``, for the LP): an LP optimum over point rows
        puts a peak between the two neighbouring row times that bracket the true optimum's
        peak, at their middle, and overshoots by about ``|f''| gap^2 / 8``, ``f''`` the
        second derivative in normalised time, ``gap`` the distance between those row times;
        one row per round at the peak halves the gap each round. So the bracket of existing
        row times around the extreme (sample times and earlier cuts) is filled evenly with
        rows at the spacing whose overshoot is a quarter of the tolerance, at most
        `_FILL_ROWS` of them (then the gap shrinks by that factor per round). Without
        ``fill`` (the QP, whose solver dislikes nearly parallel rows): `_LIMIT_CLUSTER`.

        Returns:
            the new rows ``A`` (E, D) and ``b`` (E,), in each limit's unit; E = 0 when ``x``
            meets every affine limit at every instant.
        """
        if self.limit_set.resolution == "grid":  # held at the samples only (a benchmark's rule)
            return np.zeros((0, self.dimension)), np.zeros(0)
        X = np.asarray(x, dtype=np.float64)[None, :]
        samples = self.spline.samples(X)
        near = []  # a limit can be broken between samples only where its sampled bound is over
        for limit in self.limit_set.affine:
            assert limit.order is not None
            channel, sign, bound = limit.sides
            low, high = sampled_bounds(self.spline, X, samples, limit.order)
            reach = (np.where(sign > 0, high[0][:, channel], -low[0][:, channel]) - bound) / (
                limit.scale[channel]
            )
            if (reach > LIMIT_CUT_TOLERANCE).any():
                near.append(limit.order)
        if not near:
            return np.zeros((0, self.dimension)), np.zeros(0)
        extremes = segment_extremes(self.spline, X, tuple(near))
        coefficients = self.spline.coefficients(X)[0]  # (S, n, 6)
        rows: list[FloatArray] = []
        rhs: list[FloatArray] = []
        for index, limit in enumerate(self.limit_set.affine):
            assert limit.order is not None
            if limit.order not in near:
                continue
            channel, sign, bound = limit.sides
            scale = limit.scale[channel]
            high = extremes.maximum[0, limit.order][:, channel]  # (S, K)
            low = extremes.minimum[0, limit.order][:, channel]
            excess = (np.where(sign > 0, high, -low) - bound) / scale
            when = np.where(
                sign > 0,
                extremes.argmax[0, limit.order][:, channel],
                extremes.argmin[0, limit.order][:, channel],
            )
            segment, side = np.nonzero(excess > LIMIT_CUT_TOLERANCE)
            if segment.size == 0:
                continue
            peak = when[segment, side]
            if fill:
                # |f''| at each peak, normalised: derivative order + 2 of the quintic
                curve = coefficients[segment, channel[side]]  # (B, 6)
                for _ in range(limit.order + 2):
                    curve = curve[:, 1:] * np.arange(1, curve.shape[1])
                powers = peak[:, None] ** np.arange(curve.shape[1])
                curvature = np.abs((curve * powers).sum(axis=1)) / (
                    self.spline.durations[segment] ** limit.order * scale[side]
                )
                spacing = np.sqrt(2.0 * LIMIT_CUT_TOLERANCE / np.maximum(curvature, 1e-300))
            times_list: list[FloatArray] = []
            for k in range(segment.size):
                key = (index, int(segment[k]), int(side[k]))
                known = self._cut_times.get(key, self.spline.normalised_grid)
                if np.abs(known - peak[k]).min() <= _TIME_RESOLUTION:
                    # a row holds at the peak already: what is left is the LP's round-off
                    # (HiGHS's feasibility tolerance on the scaled row)
                    times_list.append(np.zeros(0))
                    continue
                if fill:
                    before = known[known < peak[k]]
                    after = known[known > peak[k]]
                    a = before[-1] if before.size else 0.0
                    b = after[0] if after.size else 1.0
                    count = int(np.clip(np.ceil((b - a) / spacing[k]) - 1, 0, _FILL_ROWS))
                    times = np.append(np.linspace(a, b, count + 2)[1:-1], peak[k])
                else:
                    times = np.clip(peak[k] + _LIMIT_CLUSTER, 0.0, 1.0)
                gap = np.abs(times[:, None] - known[None, :]).min(axis=1)
                times = np.unique(times[gap > _TIME_RESOLUTION])
                self._cut_times[key] = np.sort(np.concatenate([known, times]))
                times_list.append(times)
            counts = np.array([t.size for t in times_list])
            A, b = limit.point_rows(
                self.spline,
                np.repeat(segment, counts),
                np.concatenate(times_list),
                np.repeat(side, counts),
            )
            live = np.any(A != 0.0, axis=1)
            rows.append(A[live])
            rhs.append(b[live])
        if not rows:
            return np.zeros((0, self.dimension)), np.zeros(0)
        A, b = np.concatenate(rows), np.concatenate(rhs)
        self.cut_A = np.concatenate([self.cut_A, A])
        self.cut_b = np.concatenate([self.cut_b, b])
        return A, b

    def limit_rows(self, families: tuple[str, ...] | None = None) -> tuple[FloatArray, FloatArray]:
        """Rows of the named limit kinds only (default: all), ``(A, b)`` with ``A @ x <= b``."""
        if families is None:
            return self.limit_A, self.limit_b
        keep = np.isin(self.limit_family, [self.families.index(f) for f in families])
        return self.limit_A[keep], self.limit_b[keep]

    # -- feasibility --------------------------------------------------------------------------

    def feasible(self, families: tuple[str, ...]) -> bool:
        """Whether the box and the named families admit any ``x`` (an LP with zero cost)."""
        if any(f in self.constant_violation for f in families):
            return False
        A, b = self.limit_rows(families)
        if A.shape[0] == 0:
            return bool(np.all(self.lower <= self.upper))
        A, b = _scaled(A, b)
        result = linprog(
            np.zeros(self.dimension),
            A_ub=A,
            b_ub=b,
            bounds=np.stack([self.lower, self.upper], axis=1),
            method="highs",
            options=_HIGHS_OPTIONS,
        )
        return bool(result.status == 0)

    # -- the solve ----------------------------------------------------------------------------

    def solve(
        self,
        extra_A: FloatArray | None = None,
        extra_b: FloatArray | None = None,
        lower: FloatArray | None = None,
        upper: FloatArray | None = None,
    ) -> ProgramSolution:
        """Minimise the problem's objective over the kinematic limits, the box and extra rows.

        Args:
            extra_A, extra_b: more rows ``extra_A @ x <= extra_b``, shapes (E, D), (E,).
            lower, upper: a box replacing the search box, shape (D,) each.

        Returns:
            the solution; ``value`` is a certified lower bound of this programme.
        """
        A = np.concatenate([self.limit_A, self.cut_A])
        b = np.concatenate([self.limit_b, self.cut_b])
        if extra_A is not None and extra_b is not None and extra_A.shape[0] > 0:
            A = np.concatenate([A, extra_A])
            b = np.concatenate([b, extra_b])
        lo = self.lower if lower is None else lower
        hi = self.upper if upper is None else upper
        if self.constant_violation:
            return ProgramSolution(
                "infeasible",
                None,
                None,
                None,
                f"the fixed start or goal state breaks the {self.constant_violation[0]} limit",
            )
        if self.kind == "squared-integral":
            return self._solve_qp(A, b, lo, hi)
        return self._solve_lp(A, b, lo, hi)

    def _jerk_cut_rows(
        self, segment: NDArray[np.int64], joint: NDArray[np.int64], t: FloatArray, n_s: int
    ) -> tuple[FloatArray, FloatArray]:
        """Epigraph rows ``+-jerk_ij(t) <= s`` at B points, scaled to a largest entry of 1.

        Args:
            segment, joint, t: shape (B,), the segment, joint and normalised time of each.
            n_s: epigraph variables, S (one per segment) or 1 (one in all).

        Returns:
            rows of shape (2B, D + n_s) over ``(x, s)`` and their right-hand sides (2B,):
            first the upper side of every point, then the lower side.
        """
        basis = np.stack([np.ones_like(t), t, t * t], axis=1)  # (B, 3)
        jerk = np.einsum("bk,dbk->bd", basis, self.jerk_matrix[:, segment, joint, :])  # (B, D)
        offset = np.einsum("bk,bk->b", basis, self.jerk_offset[segment, joint])
        s_col = np.zeros((t.size, n_s))
        s_col[np.arange(t.size), segment if n_s > 1 else 0] = -1.0
        rows = np.concatenate([np.hstack([jerk, s_col]), np.hstack([-jerk, s_col])])
        return _scaled(rows, np.concatenate([-offset, offset]))

    def _solve_lp(
        self, A: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray
    ) -> ProgramSolution:
        S, n, D = self.spline.n_segments, self.spline.n_joints, self.dimension
        per_segment = self.kind == "segment-peak-sum"
        n_s = S if per_segment else 1
        cost = np.concatenate([np.zeros(D), np.ones(n_s)])
        lp = IncrementalLP(
            cost, np.concatenate([lo, np.zeros(n_s)]), np.concatenate([hi, np.full(n_s, np.inf)])
        )
        lp.add_rows(*_scaled(np.hstack([A, np.zeros((A.shape[0], n_s))]), b))
        # jerk is linear in t on the quartic segments (both ends are exact), a parabola on
        # the last (quintic) one: start it with five times, then cut at its vertex
        ends = [(i, j, t) for i in range(S - 1) for j in range(n) for t in (0.0, 1.0)]
        last = [(S - 1, j, t) for j in range(n) for t in np.linspace(0.0, 1.0, 5)]
        start = np.array(ends + last, dtype=np.float64).reshape(-1, 3)
        lp.add_rows(
            *self._jerk_cut_rows(
                start[:, 0].astype(np.int64), start[:, 1].astype(np.int64), start[:, 2], n_s
            )
        )
        cut_times: dict[tuple[int, int], FloatArray] = {
            (S - 1, j): np.linspace(0.0, 1.0, 5) for j in range(n)
        }
        value = 0.0
        x = np.zeros(D)
        rounds = 0
        for _ in range(MAX_CUT_ROUNDS):
            rounds += 1
            result = lp.solve()
            if result.status == "infeasible":
                return ProgramSolution("infeasible", None, None, None, f"HiGHS: {result.message}")
            if result.status != "optimal" or result.x is None or result.value is None:
                return ProgramSolution("unsupported", None, None, None, f"HiGHS: {result.message}")
            x = result.x[:D]
            s = result.x[D:]
            value = result.value
            poly = self.spline.jerk_polynomials(x[None, :])[0]  # (S, n, 3)
            peaks = segment_peak_jerk(poly)  # (S, n)
            levels = s if per_segment else np.full(S, s[0])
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
                # A cluster around the vertex: the cut polyhedron then misses the parabola's
                # peak by at most |p2| (spacing)^2 / 4, so a round or two suffices.
                times = np.unique(np.clip(vertex + _CLUSTER, 0.0, 1.0))
                cut_segment += [int(i)] * times.size
                cut_joint += [int(j)] * times.size
                cut_t.append(times)
                cut_times[(int(i), int(j))] = np.concatenate([known, times])
            added = False
            if cut_t:
                lp.add_rows(
                    *self._jerk_cut_rows(
                        np.array(cut_segment), np.array(cut_joint), np.concatenate(cut_t), n_s
                    )
                )
                added = True
            new_A, new_b = self.limit_cuts(x)
            if new_A.shape[0]:
                lp.add_rows(*_scaled(np.hstack([new_A, np.zeros((new_A.shape[0], n_s))]), new_b))
                added = True
            if not added:
                break
        else:
            return ProgramSolution(
                "unsupported",
                x,
                None,
                None,
                f"cutting planes did not converge in {MAX_CUT_ROUNDS} rounds",
            )
        self.last_lp = lp
        exact = float(objective_values(self.spline, x[None, :], self.kind)[0])
        bound = min(value, exact)
        if exact - bound > 1e-9 * max(1.0, abs(exact)):
            return ProgramSolution(
                "unsupported",
                x,
                None,
                exact,
                f"LP value {value:.12g} and exact objective {exact:.12g} of its knots disagree",
            )
        return ProgramSolution(
            "optimal", x, bound, exact, f"LP optimum after {rounds} cutting-plane round(s)"
        )

    # -- squared integral ---------------------------------------------------------------------

    def quadratic(self) -> tuple[FloatArray, FloatArray, float]:
        """The squared-integral objective as ``x @ H @ x / 2 + g @ x + c``: H (D, D), g (D,)."""
        gram = np.array([[1.0, 1 / 2, 1 / 3], [1 / 2, 1 / 3, 1 / 4], [1 / 3, 1 / 4, 1 / 5]])
        weight = self.spline.durations[:, None, None, None] * gram  # (S, 1, 3, 3)
        J = self.jerk_matrix  # (D, S, n, 3)
        c0 = self.jerk_offset  # (S, n, 3)
        WJ = np.einsum("sab,dsjb->dsja", np.broadcast_to(weight[:, 0], (J.shape[1], 3, 3)), J)
        H = 2.0 * np.einsum("dsja,esja->de", J, WJ)
        g = 2.0 * np.einsum("dsja,sja->d", WJ, c0)
        Wc = np.einsum("sab,sjb->sja", weight[:, 0], c0)
        return 0.5 * (H + H.T), g, float(np.sum(c0 * Wc))

    def _solve_qp(
        self, A: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray
    ) -> ProgramSolution:
        try:
            import highspy
        except ImportError:  # pragma: no cover - depends on the environment
            return ProgramSolution(
                "unsupported",
                None,
                None,
                None,
                "squared-integral needs the QP solver of highspy (pip install highspy)",
            )
        H, g, const = self.quadratic()
        x = np.zeros(self.dimension)
        for _ in range(MAX_CUT_ROUNDS):
            solved = self._qp_once(highspy, A, b, lo, hi, H, g)
            if isinstance(solved, ProgramSolution):
                return solved
            x = solved
            new_A, new_b = self.limit_cuts(x, fill=False)
            if new_A.shape[0] == 0:
                break
            A, b = np.concatenate([A, new_A]), np.concatenate([b, new_b])
        else:
            return ProgramSolution(
                "unsupported",
                x,
                None,
                None,
                f"limit cuts did not converge in {MAX_CUT_ROUNDS} rounds",
            )
        A_s, b_s = _scaled(A, b)
        exact = float(objective_values(self.spline, x[None, :], self.kind)[0])
        # Frank-Wolfe certificate: f(z) >= f(x) + grad f(x) . (z - x) for every feasible z.
        gradient = H @ x + g
        result = linprog(
            gradient,
            A_ub=A_s if A_s.shape[0] else None,
            b_ub=b_s if A_s.shape[0] else None,
            bounds=np.stack([lo, hi], axis=1),
            method="highs",
            options=_HIGHS_OPTIONS,
        )
        if result.status != 0:
            return ProgramSolution(
                "unsupported", x, None, exact, f"certificate LP: {result.message}"
            )
        bound = min(exact, exact + float(result.fun) - float(gradient @ x))
        model_value = float(0.5 * x @ H @ x + g @ x + const)
        if abs(model_value - exact) > 1e-9 * max(1.0, abs(exact)):
            return ProgramSolution(
                "unsupported", x, None, exact, "quadratic model disagrees with objective"
            )
        if exact - bound > QP_TOLERANCE * max(abs(exact), 1e-12):
            return ProgramSolution(
                "unsupported",
                x,
                None,
                exact,
                f"QP optimum not certified: Frank-Wolfe gap {exact - bound:.3g}",
            )
        return ProgramSolution("optimal", x, bound, exact, "QP optimum, Frank-Wolfe certified")

    def _qp_once(
        self,
        highspy: Any,
        A: FloatArray,
        b: FloatArray,
        lo: FloatArray,
        hi: FloatArray,
        H: FloatArray,
        g: FloatArray,
    ) -> FloatArray | ProgramSolution:
        """One HiGHS QP solve over the rows ``A x <= b`` and the box: its x, or why not."""
        D = self.dimension
        A_s, b_s = _scaled(A, b)
        h = highspy.Highs()
        h.setOptionValue("output_flag", False)
        h.setOptionValue("primal_feasibility_tolerance", 1e-10)
        h.setOptionValue("dual_feasibility_tolerance", 1e-10)
        h.setOptionValue("qp_regularization_value", 0.0)
        h.addVars(D, lo, hi)
        h.changeColsCost(D, np.arange(D, dtype=np.int32), g)
        if A_s.shape[0]:
            starts = (np.arange(A_s.shape[0]) * D).astype(np.int32)
            index = np.tile(np.arange(D, dtype=np.int32), A_s.shape[0])
            h.addRows(
                A_s.shape[0],
                np.full(A_s.shape[0], -np.inf),
                b_s,
                A_s.size,
                starts,
                index,
                A_s.ravel(),
            )
        lower_tri = np.tril(H)
        csc_index = [np.nonzero(lower_tri[:, col])[0] for col in range(D)]
        counts = np.array([len(ix) for ix in csc_index])
        starts_h = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int32)
        index_h = np.concatenate(csc_index).astype(np.int32)
        values_h = np.concatenate([lower_tri[ix, col] for col, ix in enumerate(csc_index)])
        h.passHessian(D, len(values_h), 1, starts_h, index_h, values_h)
        h.run()
        status = h.modelStatusToString(h.getModelStatus())
        if h.getModelStatus() == highspy.HighsModelStatus.kInfeasible:
            return ProgramSolution("infeasible", None, None, None, f"HiGHS QP: {status}")
        if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            return ProgramSolution("unsupported", None, None, None, f"HiGHS QP: {status}")
        return np.clip(np.asarray(h.getSolution().col_value, dtype=np.float64), lo, hi)
