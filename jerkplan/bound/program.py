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
from functools import cached_property
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linprog

from jerkplan.bound.incremental import IncrementalLP
from jerkplan.limits import Limit, LimitSet
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.extremes import signed_maxima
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

_FIRST_SAMPLES = 8
"""An LP solve starts from the rows of about this many samples per segment (and its ends);
the other grid rows enter when a solution breaks them."""

_LAZY_MARGIN = 1e-10
"""A waiting row is added when a solution breaks it by more than this (scaled row, as
HiGHS's feasibility tolerance)."""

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


SolveStatus = Literal["optimal", "infeasible", "unsupported"]

_DERIVATIVE = np.zeros((6, 6, 6))
"""``Q^(r)_k = _DERIVATIVE[r, j, k] Q_j``: the r-th derivative's coefficients (zero-padded)."""
for _r in range(6):
    for _k in range(6 - _r):
        _DERIVATIVE[_r, _k + _r, _k] = float(np.prod(np.arange(_k + 1, _k + _r + 1)))


@dataclass(frozen=True)
class _SideTable:
    """Every side of every affine limit of a programme, flattened, shape (K,) each.

    Attributes:
        order, channel, sign, bound, scale: the side's derivative order, joint, +1 / -1,
            right-hand side and normalisation (`Limit.sides`, `Limit.scale`).
        limit: index of its limit in ``limit_set.affine``.
        first: shape (L,), the first flat index of each limit's sides.
        power: shape (S, 4), ``T^-order delta^2 / 8``: the sampled bound's slack factor.
        power_exact: shape (S, 4), ``T^-order``.
    """

    order: NDArray[np.int64]
    channel: NDArray[np.int64]
    sign: FloatArray
    bound: FloatArray
    scale: FloatArray
    limit: NDArray[np.int64]
    first: NDArray[np.int64]
    power: FloatArray
    power_exact: FloatArray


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


def _new_times(known: FloatArray, times: FloatArray) -> FloatArray:
    """``times`` (sorted, unique) less those within `_TIME_RESOLUTION` of ``known``."""
    gap = np.abs(times[:, None] - known[None, :]).min(axis=1)
    return np.unique(times[gap > _TIME_RESOLUTION])


def _bracket_fill(known: FloatArray, peak: float, spacing: float) -> FloatArray:
    """New cut times around a violated peak: its bracket filled evenly, and the peak itself.

    An LP optimum over rows at times ``known`` puts the peak of the function it relaxes in
    the middle of the two row times that bracket the true optimum's peak, and overshoots by
    about ``|f''| gap^2 / 8`` (the gap between them): one row per round at the peak only
    halves the gap. So the bracket ``(a, b)`` of ``known`` around ``peak`` gets rows at
    ``spacing`` (the caller's, for an overshoot within tolerance), at most `_FILL_ROWS` of
    them: then the gap shrinks by that factor per round.

    Args:
        known: shape (K,), the row times held (normalised, in [0, 1]).
        peak: the violated peak's time.
        spacing: the row spacing whose overshoot is within tolerance.
    """
    below, above = known[known < peak], known[known > peak]
    a = float(below.max()) if below.size else 0.0
    b = float(above.min()) if above.size else 1.0
    count = int(np.clip(np.ceil((b - a) / max(spacing, 1e-300)) - 1, 0, _FILL_ROWS))
    return _new_times(known, np.append(np.linspace(a, b, count + 2)[1:-1], peak))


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
        cut_scale: shape (E,), the scale of each cut's limit side (its normalised unit).
        last_lp: the model of the last LP solve (`IncrementalLP`, over ``(x, s)``: its rows
            are those it ended with), or None.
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
        self.cut_scale = np.zeros(0)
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
        position: list[NDArray[np.int64]] = []
        for index, limit in enumerate(self.limit_set.affine):
            A, b = limit.affine_rows(self.spline)
            constant = ~np.any(A != 0.0, axis=1)
            sides = A.shape[0] // (self.spline.n_segments * self.spline.samples_per_segment)
            sample = np.arange(A.shape[0]) // max(sides, 1)  # rows are sample-major
            position.append((sample % self.spline.samples_per_segment)[~constant])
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
        # the rows an LP solve starts from (`_solve_lp`): every few samples and segment ends
        last = self.spline.samples_per_segment - 1
        stride = max(1, last // _FIRST_SAMPLES)
        at = np.concatenate(position) if position else np.zeros(0, dtype=np.int64)
        self.limit_first = (at % stride == 0) | (at == last)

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
        none = np.zeros((0, self.dimension)), np.zeros(0)
        if self.limit_set.resolution == "grid" or not self.limit_set.affine:
            return none  # grid: held at the samples only (a benchmark's rule)
        table = self._side_table
        spline = self.spline
        X = np.asarray(x, dtype=np.float64)[None, :]
        # Q^(r) of every segment and joint, r = 0..5, zero-padded: (S, n, 6, 6)
        derivatives = np.einsum("snj,rjk->snrk", spline.coefficients(X)[0], _DERIVATIVE)
        samples = spline.samples(X)[0]  # (4, S, Ns, n)
        # 1. where a side can be broken between samples at all: the rigorous sampled bound of
        #    `sampled_bounds` (largest sample + max |f''| delta^2 / 8), no root finding
        curvature = np.abs(derivatives[:, :, 2:]).sum(axis=-1)  # (S, n, 4): of orders 0..3
        order, channel, sign = table.order, table.channel, table.sign
        slack = curvature[:, channel, order] * table.power[:, order]  # (S, K)
        high = samples.max(axis=2)[order, :, channel].T  # (S, K)
        low = samples.min(axis=2)[order, :, channel].T
        reach = (np.where(sign > 0, high, -low) + slack - table.bound) / table.scale
        segment, side = np.nonzero(reach > LIMIT_CUT_TOLERANCE)
        if segment.size == 0:
            return none
        # 2. the exact extremes of those segments and sides only, one batched root finding
        polynomials = derivatives[segment, channel[side], order[side]]  # (B, 6)
        polynomials = polynomials * table.power_exact[segment, order[side]][:, None]
        value, when = signed_maxima(polynomials, sign[side].astype(np.float64))
        broken = (value - table.bound[side]) / table.scale[side] > LIMIT_CUT_TOLERANCE
        if not broken.any():
            return none
        segment, side, when = segment[broken], side[broken], when[broken]
        rows: list[FloatArray] = []
        rhs: list[FloatArray] = []
        units: list[FloatArray] = []
        for index in np.unique(table.limit[side]):
            limit = self.limit_set.affine[int(index)]
            mine = table.limit[side] == index
            local = side[mine] - table.first[index]  # the side's index within its limit
            times = self._cut_times_for(
                int(index), limit, segment[mine], local, when[mine], derivatives, fill
            )
            counts = np.array([t.size for t in times])
            if counts.sum() == 0:
                continue
            A, b = limit.point_rows(
                spline,
                np.repeat(segment[mine], counts),
                np.concatenate(times),
                np.repeat(local, counts),
            )
            live = np.any(A != 0.0, axis=1)
            rows.append(A[live])
            rhs.append(b[live])
            units.append(np.repeat(table.scale[side[mine]], counts)[live])
        if not rows:
            return none
        A, b = np.concatenate(rows), np.concatenate(rhs)
        self.cut_A = np.concatenate([self.cut_A, A])
        self.cut_b = np.concatenate([self.cut_b, b])
        self.cut_scale = np.concatenate([self.cut_scale, np.concatenate(units)])
        return A, b

    @cached_property
    def _side_table(self) -> _SideTable:
        """Every side of every affine limit, flattened (`_SideTable`)."""
        parts: dict[str, list[FloatArray]] = {
            key: [] for key in ("order", "channel", "sign", "bound", "scale", "limit")
        }
        first = []
        count = 0
        for index, limit in enumerate(self.limit_set.affine):
            assert limit.order is not None
            channel, sign, bound = limit.sides
            first.append(count)
            count += channel.size
            parts["order"].append(np.full(channel.size, limit.order))
            parts["channel"].append(channel)
            parts["sign"].append(sign)
            parts["bound"].append(bound)
            parts["scale"].append(limit.scale[channel])
            parts["limit"].append(np.full(channel.size, index))
        flat = {key: np.concatenate(value) for key, value in parts.items()}
        durations = self.spline.durations
        delta = 1.0 / (self.spline.samples_per_segment - 1)
        power_exact = durations[:, None] ** -np.arange(4, dtype=np.float64)  # (S, 4)
        return _SideTable(
            order=flat["order"].astype(np.int64),
            channel=flat["channel"].astype(np.int64),
            sign=flat["sign"],
            bound=flat["bound"],
            scale=flat["scale"],
            limit=flat["limit"].astype(np.int64),
            first=np.array(first, dtype=np.int64),
            power=power_exact * delta * delta / 8.0,
            power_exact=power_exact,
        )

    def _cut_times_for(
        self,
        index: int,
        limit: Limit,
        segment: NDArray[np.int64],
        side: NDArray[np.int64],
        peak: FloatArray,
        derivatives: FloatArray,
        fill: bool,
    ) -> list[FloatArray]:
        """New row times (normalised) of one limit at its violated extremes (`limit_cuts`).

        Args:
            index: the limit's place in ``limit_set.affine``.
            segment, side, peak: shape (B,), each violated extreme's segment, side and time.
            derivatives: ``Q^(k)`` of the point, k = 0..5, zero-padded: (S, n, 6, 6).
            fill: fill the bracket (the LP) or add `_LIMIT_CLUSTER` (the QP).

        Returns:
            B arrays of times, none already held; the held times are updated.
        """
        order = limit.order
        assert order is not None
        channel = limit.sides[0]
        scale = limit.scale[channel]
        if fill:
            # |f''| at each peak, normalised: derivative order + 2 of the quintic
            curve = derivatives[segment, channel[side], order + 2]  # (B, 6), zero-padded
            powers = peak[:, None] ** np.arange(curve.shape[1])
            curvature = np.abs((curve * powers).sum(axis=1)) / (
                self.spline.durations[segment] ** order * scale[side]
            )
            spacing = np.sqrt(2.0 * LIMIT_CUT_TOLERANCE / np.maximum(curvature, 1e-300))
        out: list[FloatArray] = []
        for k in range(segment.size):
            key = (index, int(segment[k]), int(side[k]))
            known = self._cut_times.get(key, self.spline.normalised_grid)
            if np.abs(known - peak[k]).min() <= _TIME_RESOLUTION:
                # a row holds at the peak already: what is left is the LP's round-off
                # (HiGHS's feasibility tolerance on the scaled row)
                out.append(np.zeros(0))
                continue
            if fill:
                times = _bracket_fill(known, float(peak[k]), float(spacing[k]))
            else:
                times = _new_times(known, np.clip(peak[k] + _LIMIT_CLUSTER, 0.0, 1.0))
            self._cut_times[key] = np.sort(np.concatenate([known, times]))
            out.append(times)
        return out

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
        first = np.concatenate([self.limit_first, np.ones(self.cut_b.size, dtype=bool)])
        if extra_A is not None and extra_b is not None and extra_A.shape[0] > 0:
            A = np.concatenate([A, extra_A])
            b = np.concatenate([b, extra_b])
            first = np.concatenate([first, np.ones(extra_b.size, dtype=bool)])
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
        return self._solve_lp(A, b, lo, hi, first)

    def _jerk_cut_rows(
        self,
        segment: NDArray[np.int64],
        joint: NDArray[np.int64],
        t: FloatArray,
        n_s: int,
        unit: float = np.inf,
    ) -> tuple[FloatArray, FloatArray]:
        """Epigraph rows ``+-jerk_ij(t) <= s`` at B points, scaled to a largest entry of 1.

        Args:
            segment, joint, t: shape (B,), the segment, joint and normalised time of each.
            n_s: epigraph variables, S (one per segment) or 1 (one in all).
            unit: the largest divisor of a row (rad/s^3): a row is divided by its largest
                entry or by this, whichever is smaller, so that HiGHS's feasibility tolerance
                on it is at most 1e-10 ``unit`` of jerk.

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
        rhs = np.concatenate([-offset, offset])
        divisor = np.minimum(np.abs(rows).max(axis=1), unit)
        return rows / divisor[:, None], rhs / divisor

    def _solve_lp(
        self,
        A: FloatArray,
        b: FloatArray,
        lo: FloatArray,
        hi: FloatArray,
        first: NDArray[np.bool_],
    ) -> ProgramSolution:
        """The LP by cutting planes in one warm-started model (`IncrementalLP`).

        Rows ``A x <= b`` (R, D) enter lazily: the model starts from those marked ``first``
        (R,); a row another solve's point breaks by more than HiGHS's feasibility tolerance is
        added and the LP re-solved, before any cut is looked for. The LP ends with every row
        met to that tolerance and optimal over a subset of them, so it is the optimum over
        all of them. Then the jerk epigraph cuts and the limit cuts, each round re-solved from
        the last basis, until no cut is needed.
        """
        S, n, D = self.spline.n_segments, self.spline.n_joints, self.dimension
        per_segment = self.kind == "segment-peak-sum"
        n_s = S if per_segment else 1
        cost = np.concatenate([np.zeros(D), np.ones(n_s)])
        lp = IncrementalLP(
            cost, np.concatenate([lo, np.zeros(n_s)]), np.concatenate([hi, np.full(n_s, np.inf)])
        )
        self.last_lp = lp
        rows, rhs = _scaled(np.hstack([A, np.zeros((A.shape[0], n_s))]), b)
        lp.add_rows(rows[first], rhs[first])
        waiting, waiting_rhs = rows[~first], rhs[~first]
        # jerk is linear in t on the quartic segments (both ends are exact), a parabola on
        # the last (quintic) one: start it with five times, the other sample times waiting
        # like the grid rows, then cut at its vertex
        grid = self.spline.normalised_grid
        held = np.isin(np.arange(grid.size), np.linspace(0, grid.size - 1, 5).round())
        ends = [(i, j, t) for i in range(S - 1) for j in range(n) for t in (0.0, 1.0)]
        last = [(S - 1, j, t) for j in range(n) for t in grid]
        start = np.array(ends + last, dtype=np.float64).reshape(-1, 3)
        jerk_rows, jerk_rhs = self._jerk_cut_rows(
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
                # The cut polyhedron misses the parabola's peak by |p2| gap^2 / 4 (gap: the
                # cut times bracketing it): fill the bracket at a quarter of the tolerance.
                spacing = np.sqrt(tolerance / max(abs(float(p2)), 1e-300))
                times = _bracket_fill(known, vertex, float(spacing))
                if times.size == 0:
                    continue
                cut_segment += [int(i)] * times.size
                cut_joint += [int(j)] * times.size
                cut_t.append(times)
                cut_times[(int(i), int(j))] = np.sort(np.concatenate([known, times]))
            added = False
            if cut_t:
                lp.add_rows(
                    *self._jerk_cut_rows(
                        np.array(cut_segment),
                        np.array(cut_joint),
                        np.concatenate(cut_t),
                        n_s,
                        # HiGHS's tolerance at most half the cut tolerance on these rows
                        unit=0.5 * max(value, 1e-300),
                    )
                )
                added = True
            added = self._add_limit_cuts(lp, x, n_s) or added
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

    def _add_limit_cuts(self, lp: IncrementalLP, x: FloatArray, n_s: int) -> bool:
        """Add the limit cuts of ``x`` (`limit_cuts`) to ``lp``; whether there were any.

        A row's unit is at most half its limit's scale, so that HiGHS's feasibility tolerance
        on it is at most half `LIMIT_CUT_TOLERANCE` in normalised excess.
        """
        new_A, new_b = self.limit_cuts(x)
        if new_A.shape[0] == 0:
            return False
        unit = np.minimum(np.abs(new_A).max(axis=1), 0.5 * self.cut_scale[-new_A.shape[0] :])
        cut = np.hstack([new_A, np.zeros((new_A.shape[0], n_s))]) / unit[:, None]
        lp.add_rows(cut, new_b / unit)
        return True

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
