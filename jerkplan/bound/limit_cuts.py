"""Cutting planes of the affine limits at their exact extremes between the grid samples.

The grid rows (`jerkplan.bound.rows`) hold q, v, a and jerk at the samples only; a limit
holds at every instant. `LimitCuts` finds the segments, joints and sides where a solution
breaks a limit between samples (its exact polynomial extreme, `signed_maxima`) and returns
the rows of that limit at the extreme's time and around it (`Limit.point_rows`). Each row
is the bound at one instant, so it holds for every feasible trajectory: the cuts found are
kept for the programme's later solves.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from jerkplan.bound.cut_times import TIME_RESOLUTION, bracket_fill, new_times
from jerkplan.limits import Limit, LimitSet
from jerkplan.problem.model import FloatArray
from jerkplan.trajectory.extremes import signed_maxima
from jerkplan.trajectory.spline import KnotSpline

LIMIT_CUT_TOLERANCE = 1e-10
"""Normalised excess of an exact q, v, a or jerk extreme over its bound at which the cuts
stop: a tenth of `jerkplan.limits.FEASIBILITY_TOLERANCE`."""

_LIMIT_CLUSTER = np.array([0.0, -1e-2, 1e-2])
"""Offsets (normalised time) of the limit cuts added around a violated extreme (the QP's)."""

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


class LimitCuts:
    """The limit cuts of one programme, found so far and to come.

    Args:
        limit_set: the problem's limits; its affine ones are cut.
        spline: the problem's spline (D knot parameters, S segments, n joints).

    Attributes:
        cut_A, cut_b: the cutting planes found so far at exact extremes between samples
            (`new_cuts`), shape (E, D), (E,), in each limit's unit.
        cut_scale: shape (E,), the scale of each cut's limit side (its normalised unit).
    """

    def __init__(self, limit_set: LimitSet, spline: KnotSpline) -> None:
        self.limit_set = limit_set
        self.spline = spline
        self.dimension = spline.dimension
        self.cut_A = np.zeros((0, self.dimension))
        self.cut_b = np.zeros(0)
        self.cut_scale = np.zeros(0)
        # row times held per (affine limit, segment, side): the samples, then the cuts
        self._cut_times: dict[tuple[int, int, int], FloatArray] = {}

    def new_cuts(self, x: FloatArray, *, fill: bool = True) -> tuple[FloatArray, FloatArray]:
        """Cutting planes of the affine limits that ``x`` (shape (D,)) breaks between samples.

        For every limit, segment, joint and side whose exact extreme (`segment_extremes`)
        exceeds the bound by more than `LIMIT_CUT_TOLERANCE` (normalised), the rows of that
        side at the extreme's time and at more times around it (`Limit.point_rows`). Each
        row is the bound at one instant, so it holds for every feasible trajectory: the rows
        are kept for the programme's later solves (``cut_A``, ``cut_b``; its grid rows stay
        the grid rows).

        The times around the extreme (``fill``, for the LP): an LP optimum over point rows
        puts a peak between the two neighbouring row times that bracket the true optimum's
        peak, at their middle, and overshoots by about ``|f''| gap^2 / 8``, ``f''`` the
        second derivative in normalised time, ``gap`` the distance between those row times;
        one row per round at the peak halves the gap each round. So the bracket of existing
        row times around the extreme (sample times and earlier cuts) is filled evenly with
        rows at the spacing whose overshoot is a quarter of the tolerance, at most
        `FILL_ROWS` of them (then the gap shrinks by that factor per round). Without
        ``fill`` (the QP, whose solver dislikes nearly parallel rows): `_LIMIT_CLUSTER`.

        Returns:
            the new rows ``A`` (E, D) and ``b`` (E,), in each limit's unit; E = 0 when ``x``
            meets every affine limit at every instant.
        """
        none = np.zeros((0, self.dimension)), np.zeros(0)
        if not self.limit_set.rule.between_samples or not self.limit_set.affine:
            return none  # held at the samples only (the `Grid` rule, for comparisons)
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
            key: [] for key in ("order", "sign", "bound", "scale", "limit")
        }
        channels: list[NDArray[np.int64]] = []
        first = []
        count = 0
        for index, limit in enumerate(self.limit_set.affine):
            assert limit.order is not None
            channel, sign, bound = limit.sides
            first.append(count)
            count += channel.size
            parts["order"].append(np.full(channel.size, limit.order))
            channels.append(channel)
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
            channel=np.concatenate(channels).astype(np.int64),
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
        """New row times (normalised) of one limit at its violated extremes (`new_cuts`).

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
            if np.abs(known - peak[k]).min() <= TIME_RESOLUTION:
                # a row holds at the peak already: what is left is the LP's round-off
                # (HiGHS's feasibility tolerance on the scaled row)
                out.append(np.zeros(0))
                continue
            if fill:
                times = bracket_fill(known, float(peak[k]), float(spacing[k]))
            else:
                times = new_times(known, np.clip(peak[k] + _LIMIT_CLUSTER, 0.0, 1.0))
            self._cut_times[key] = np.sort(np.concatenate([known, times]))
            out.append(times)
        return out
