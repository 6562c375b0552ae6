"""Continuous-time peaks of the dynamic limits between the grid samples.

Torque, base force, base moment and base attitude are smooth functions of time between the
knots (the spline is a polynomial there; its jerk jumps at the knots, so their derivatives
may jump there, and every knot is a sample). For each side of each dynamic limit, per sample
interval ``[t_k, t_{k+1}]`` of width ``h``:

**Coverage bound, from the samples alone.** Linear interpolation misses a function ``f`` by
at most ``M2 h^2 / 8`` on an interval where ``|f''| <= M2``, so

    max over the interval of f <= max(f_k, f_{k+1}) + M2 h^2 / 8.

``M2`` is estimated as `CURVATURE_SAFETY` (= 2) times the largest ``|f_{j-1} - 2 f_j +
f_{j+1}| / h^2`` over the stencils centred at ``k - 1 .. k + 2`` within the segment: each such
second difference equals ``f''`` at some point of its stencil, so the estimate holds whenever
``|f''|`` varies by less than a factor 2 across three samples (true at any sampling that
resolves the motion; a segment with fewer than 3 samples has no estimate, and its bound is
``+inf``). It is an estimate, not a proof: a motion whose curvature changes by more than
that across four samples (an unresolved oscillation) can beat it. This bound is what the GA
screens with (the `Screen` rule), and what decides which intervals are searched.

**Located peaks, on the exact dynamics.** Every interval whose bound comes within
`REFINE_MARGIN` (normalised) of the limit is searched, and, as the caller asks
(`PeakSearch`), every one whose bound reaches the side's largest sample (where the side's
own maximum may be) or the largest sample of any side of its limit (where the limit's worst
may be), all of them at once in one or two batched dynamics calls. Round 1: 7 equally
spaced interior points and a cluster of 16 points spaced ``d = h / 96`` around the maximum
of the cubic through the four nearest samples. When the
best point has cluster points on both sides (or is an end of the interval) the peak is
*settled*; otherwise round 2 puts a second cluster around the vertex of the parabola through
the best point and its neighbours. Clusters sit on a fixed lattice of the interval
(``t_k + (j + 1/2) d``, the second round's ``t_k + (j + 1/4) d``), so a trajectory searched
again nearby is evaluated at the same instants. The interval's maximum is that of the
quartic through the best point and two lattice neighbours on each side (value error of
order ``M5 d^5``; where the five points are not evenly spaced, the vertex of the parabola
through three, error at most ``M3 d^3 / (9 sqrt 3)``, about 1e-10 N m on the demo's torque);
its time is located within ``+- d``. The located value is then the same combination of the
dynamics at the same times while the best point stays, so the polish's constraints are
smooth in the knots (the parabola's ~1e-11 jitter from call to call stalled SLSQP's line
searches). A trajectory searched again nearby (the polish asks for one point after another)
starts from the clusters around its previous peaks, evaluated in the same call as the grid.
Intervals left unsearched keep the larger end sample and are covered by their bound, which
is below the limit by the margin. Each searched interval also gets a bound from its
evaluated points (each gap ``g`` with ``M2 g^2 / 8``).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from jerkplan.limits.contract import Limit
from jerkplan.limits.intervals import IntervalPeaks
from jerkplan.limits.motion import PointMotion, PointQuery, SampledMotion, point_values
from jerkplan.trajectory.spline import KnotSpline

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

PeakSearch = Literal["near", "worst", "every"]
"""Which sample intervals `interval_peaks` searches on the exact dynamics:

- ``near``: those whose coverage bound comes near the limit: feasibility needs no more, and
  elsewhere the bound shows the limit met (the `Certify` rule: the polish, the certificate);
- ``worst``: also those where the limit's worst instant may be, far from the limit too:
  the interval whose maximum is the largest of all the limit's sides is among them, so the
  limit's worst value and margin are located (the `Report` rule);
- ``every``: also those where each side's own maximum may be: `Limit.peak` located for every
  side (the `Peaks` rule: peak objectives; a per-joint comparison).

An interval left out has a coverage bound below the value that decides (the limit, the
limit's largest sample, the side's largest sample), so it cannot hold what is asked for.
"""

CURVATURE_SAFETY = 2.0
"""Factor on the largest nearby second difference that estimates ``max |f''|`` (above)."""

REFINE_MARGIN = 1e-2
"""An interval whose coverage bound is within this (normalised) of its limit is searched."""

_COARSE = 8
"""The first round splits the interval into this many equal parts (7 interior points)."""

_FINE = 16
BRACKET_DIVISIONS = 96
"""... and adds ``_FINE`` points spaced ``h / BRACKET_DIVISIONS`` around the samples' guess."""

_SAME_TIME = 1e-9
"""Points closer than this (a fraction of the interval) are one instant."""

_CUBIC_THROUGH_FOUR = np.linalg.inv(np.vander(np.arange(4.0), 4, increasing=True))
"""Coefficients of the cubic through values at u = 0, 1, 2, 3: ``c = _CUBIC_THROUGH_FOUR @ f``."""

PointEvaluator = Callable[[IntArray, IntArray, IntArray, FloatArray], PointMotion]
"""``(population, segment, sample, t) -> PointMotion`` at B points (`MotionSampler.at_points`)."""


def _side_values(limit: Limit, values: FloatArray) -> FloatArray:
    """``sign * value - rhs`` per side: values (..., channels) -> (..., K)."""
    channel, sign, rhs = limit.sides
    return np.asarray(sign * values[..., channel] - rhs)


def coverage_bounds(spline: KnotSpline, excess: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The larger end and the coverage bound of every sample interval.

    Args:
        spline: the problem's spline (the grid).
        excess: shape (P, S, Ns, K), a side's excess at every sample.

    Returns:
        ``ends`` and ``bound``, each of shape (P, S, Ns - 1, K).
    """
    ends = np.maximum(excess[:, :, :-1], excess[:, :, 1:])
    Ns = spline.samples_per_segment
    if Ns < 3:
        return ends, np.full_like(ends, np.inf)
    second = np.abs(
        excess[:, :, :-2] - 2.0 * excess[:, :, 1:-1] + excess[:, :, 2:]
    )  # centres 1..Ns-2
    # per sample centre j in 0..Ns-1 (ends get their neighbour's), then per interval k the
    # stencils centred at k-1 .. k+2
    centred = np.concatenate([second[:, :, :1], second, second[:, :, -1:]], axis=2)  # (.., Ns, K)
    padded = np.concatenate([centred[:, :, :1], centred, centred[:, :, -1:]], axis=2)
    stacked = np.stack([padded[:, :, j : j + Ns - 1] for j in range(4)], axis=0)
    largest = stacked.max(axis=0)  # second difference = f'' h^2, so M2 h^2 = safety * largest
    return ends, ends + CURVATURE_SAFETY * largest / 8.0


def screen_bounds(
    limits: tuple[Limit, ...], motion: SampledMotion, spline: KnotSpline
) -> dict[str, IntervalPeaks]:
    """The GA's screening rule: per segment, the largest sample plus ``M2 h^2 / 8``.

    The coverage bound with one curvature estimate per segment (`CURVATURE_SAFETY` times the
    largest second difference in it): never below any interval's bound of
    `coverage_bounds`, and one reduction per segment, so it costs about as much as reading the
    samples. Works for every limit (its `Limit.source`).

    Returns:
        per limit kind, `IntervalPeaks` with one entry per segment (S, not S * (Ns - 1)).
    """
    P, S, Ns = motion.population, spline.n_segments, spline.samples_per_segment
    found: dict[str, IntervalPeaks] = {}
    for limit in limits:
        values = None if limit.terminal else limit.source(motion)
        if values is None:
            continue
        # per channel first (both sides of a joint share the curvature), then per side
        # samples last and contiguous: numpy reduces a short middle axis slowly
        per_sample = np.ascontiguousarray(np.moveaxis(values.reshape(P, S, Ns, -1), 2, -1))
        channel, sign, rhs = limit.sides
        high, low = per_sample.max(axis=-1), per_sample.min(axis=-1)  # (P, S, C)
        top = np.where(sign > 0, high[..., channel], -low[..., channel]) - rhs
        if Ns < 3:
            bound = np.full_like(top, np.inf)
        else:
            second = per_sample[..., :-2] - 2.0 * per_sample[..., 1:-1] + per_sample[..., 2:]
            curvature = np.abs(second).max(axis=-1)[..., channel]
            bound = top + CURVATURE_SAFETY * curvature / 8.0
        # the time of a screening bound is not kept: the segment's start stands for it
        time = np.broadcast_to(spline.knot_times[:-1, None], bound.shape[1:])
        found[limit.kind] = IntervalPeaks(
            excess=bound,
            time=np.broadcast_to(time, bound.shape),
            located=np.zeros(bound.shape, dtype=bool),
            bound=bound,
        )
    return found


@dataclass(frozen=True)
class WarmStart:
    """Clusters of `_FINE` points around peaks located for one earlier trajectory.

    Attributes:
        kinds: limit kind of each entry, (L,).
        interval, side: interval index (segment-major) and side of each entry, (L,) each.
        t: normalised time of each entry's peak, (L,).
        segment, sample: each entry's segment and its interval's first sample, (L,) each.
        cluster: each entry's cluster times (normalised, in the segment), (L, _FINE).
        points: the dynamics at `query` for the current trajectory, or None before the call.
    """

    kinds: tuple[str, ...]
    interval: IntArray
    side: IntArray
    t: FloatArray
    segment: IntArray
    sample: IntArray
    cluster: FloatArray
    points: PointMotion | None = None

    @property
    def count(self) -> int:
        return int(self.interval.size)

    @staticmethod
    def of(peaks: Mapping[str, IntervalPeaks], spline: KnotSpline) -> WarmStart:
        """The located peaks of a motion of one trajectory."""
        kinds: list[str] = []
        intervals: list[IntArray] = []
        sides: list[IntArray] = []
        times: list[FloatArray] = []
        Ns = spline.samples_per_segment
        for kind, found in peaks.items():
            interval, side = np.nonzero(found.located[0])
            seg = interval // (Ns - 1)
            kinds += [kind] * interval.size
            intervals.append(interval)
            sides.append(side)
            times.append(
                (found.time[0, interval, side] - spline.knot_times[seg]) / spline.durations[seg]
            )
        empty = np.zeros(0, dtype=np.int64)
        interval = np.concatenate(intervals or [empty]).astype(np.int64)
        t = np.concatenate(times or [np.zeros(0)])
        segment, sample = np.divmod(interval, Ns - 1)
        grid = spline.normalised_grid
        width = grid[sample + 1] - grid[sample]
        cluster = _cluster(np.clip(t, grid[sample], grid[sample + 1]), grid[sample], width)
        return WarmStart(
            tuple(kinds),
            interval,
            np.concatenate(sides or [empty]).astype(np.int64),
            t,
            segment,
            sample,
            cluster,
        )

    def query(self, spline: KnotSpline, population: int = 1) -> PointQuery:
        """The cluster points of every entry for each of ``population`` trajectories
        (trajectory-major, then entry, then point)."""
        per = self.count * _FINE
        return (
            np.repeat(np.arange(population, dtype=np.int64), per),
            np.tile(np.repeat(self.segment, _FINE), population),
            np.tile(np.repeat(self.sample, _FINE), population),
            np.tile(self.cluster.reshape(-1), population),
        )

    def match(
        self, key: IntArray, jobs: list[Any], spline: KnotSpline
    ) -> tuple[IntArray, FloatArray, FloatArray]:
        """For chosen rows (key: trajectory, job index, interval, side; (B, 4)) the warm row
        that matches (trajectory * L + entry, or -1), and every warm row's cluster times and
        side values, (P * L, _FINE)."""
        assert self.points is not None
        L = self.count
        population = self.points.tau.shape[0] // (L * _FINE)
        times = np.tile(self.cluster, (population, 1))
        values = np.full((population * L, _FINE), -np.inf)
        kinds = np.array(self.kinds)
        job = np.full(L, -1)  # each entry's job, -1 for a kind no job has
        for index, (limit, *_) in enumerate(jobs):
            mine = np.flatnonzero(kinds == limit.kind)
            if mine.size == 0:
                continue
            job[mine] = index
            raw = point_values(limit.kind, self.points)
            assert raw is not None
            channel, sign, rhs = limit.sides
            side = self.side[mine]  # (E,)
            rows = (np.arange(population)[:, None] * L + mine[None, :]).ravel()  # (P * E,)
            columns = rows[:, None] * _FINE + np.arange(_FINE)[None, :]
            which = np.tile(side, population)
            values[rows] = sign[which, None] * raw[columns, channel[which, None]] - rhs[which, None]
        # rows whose (job, interval, side) is an entry's (each entry is one such triple)
        row = np.full(key.shape[0], -1)
        present = np.flatnonzero(job >= 0)
        if present.size:
            span = max(int(key[:, 2].max(initial=0)), int(self.interval.max(initial=0))) + 1
            sides = max(int(key[:, 3].max(initial=0)), int(self.side.max(initial=0))) + 1
            entry_code = (job[present] * span + self.interval[present]) * sides + self.side[present]
            order = np.argsort(entry_code, kind="stable")
            ordered = entry_code[order]
            code = (key[:, 1] * span + key[:, 2]) * sides + key[:, 3]
            at = np.minimum(np.searchsorted(ordered, code), ordered.size - 1)
            hit = ordered[at] == code
            row[hit] = key[hit, 0] * L + present[order[at[hit]]]
        return row, times, values


def interval_peaks(
    limits: tuple[Limit, ...],
    motion: SampledMotion,
    spline: KnotSpline,
    evaluate: PointEvaluator,
    warm: WarmStart | None = None,
    search: PeakSearch = "every",
) -> dict[str, IntervalPeaks]:
    """The maxima of every side of the dynamic ``limits`` over every sample interval.

    Args:
        limits: dynamic limits that are set.
        motion: the grid motion of P trajectories.
        spline: the problem's spline.
        evaluate: the exact dynamics at arbitrary points.
        warm: clusters already evaluated around the peaks of a previous, nearby motion
            (`WarmStart`); an interval chosen again starts from its cluster, saving a call.
        search: which intervals are searched besides those near a limit (`PeakSearch`).

    Returns:
        per limit kind, its `IntervalPeaks` (intervals segment-major, ``S * (Ns - 1)``).
    """
    P, Ns = motion.population, spline.samples_per_segment
    grid = spline.normalised_grid
    h_norm = np.diff(grid)  # (Ns-1,)
    starts = spline.knot_times[:-1, None] + spline.durations[:, None] * grid[None, :-1]
    found: dict[str, IntervalPeaks] = {}
    # every limit's sides side by side (columns), so that each step runs once for all
    present = [
        (limit, values)
        for limit in limits
        if not limit.terminal and (values := limit.source(motion)) is not None
    ]
    if not present:
        return found
    S = spline.n_segments
    all_excess = np.concatenate(
        [_side_values(limit, values).reshape(P, S, Ns, -1) for limit, values in present], axis=3
    )  # (P, S, Ns, columns)
    all_ends, all_bound = coverage_bounds(spline, all_excess)
    scale = np.concatenate([limit.scale[limit.sides[0]] for limit, _ in present])
    # near the limit, and as ``search`` asks where a side's or a limit's maximum may be
    offsets = np.cumsum([0, *(limit.sides[0].size for limit, _ in present)])
    wanted = all_bound / scale >= -REFINE_MARGIN
    if search != "near":
        # the largest sample of each side, or of each limit over its sides: an interval whose
        # bound is below it holds neither the side's nor the limit's maximum
        top = all_excess.max(axis=2, keepdims=True).max(axis=1, keepdims=True)  # (P,1,1,C)
        if search == "worst":
            for start, stop in itertools.pairwise(offsets):
                top[..., start:stop] = top[..., start:stop].max(axis=3, keepdims=True)
        wanted |= all_bound >= top
    jobs: list[tuple[Limit, FloatArray, FloatArray, FloatArray, tuple[IntArray, ...]]] = []
    for (limit, _), start, stop in zip(present, offsets[:-1], offsets[1:], strict=True):
        columns = slice(int(start), int(stop))
        jobs.append(
            (
                limit,
                all_excess[..., columns],
                all_ends[..., columns],
                all_bound[..., columns],
                np.nonzero(wanted[..., columns]),
            )
        )
    if not any(job[4][0].size for job in jobs):
        unsearched = _unsearched(all_excess, all_ends, all_bound, starts, spline)
        for (limit, _), start, stop in zip(present, offsets[:-1], offsets[1:], strict=True):
            found[limit.kind] = _columns(unsearched, int(start), int(stop))
        return found
    # ---- one batched search over every chosen interval of every limit -------------------
    owner = np.concatenate([np.full(job[4][0].size, i) for i, job in enumerate(jobs)])
    p = np.concatenate([job[4][0] for job in jobs]).astype(np.int64)
    seg = np.concatenate([job[4][1] for job in jobs]).astype(np.int64)
    k = np.concatenate([job[4][2] for job in jobs]).astype(np.int64)
    side = np.concatenate([job[4][3] for job in jobs]).astype(np.int64)
    B = p.size
    left = np.concatenate([job[1][job[4][0], job[4][1], job[4][2], job[4][3]] for job in jobs])
    right = np.concatenate([job[1][job[4][0], job[4][1], job[4][2] + 1, job[4][3]] for job in jobs])

    def values_at(*parts: tuple[IntArray, FloatArray]) -> list[FloatArray]:
        """Side excess of chosen intervals at normalised times, in ONE batched call: per
        part, (chosen (C,), t (C, R)) -> (C, R)."""
        rows = np.concatenate([np.repeat(chosen, t.shape[1]) for chosen, t in parts])
        points = evaluate(
            p[rows], seg[rows], k[rows], np.concatenate([t.ravel() for _, t in parts])
        )
        out = np.empty(rows.size)
        owners, sides = owner[rows], side[rows]
        for index, job in enumerate(jobs):
            mine = owners == index
            if not mine.any():
                continue
            raw = point_values(job[0].kind, points)
            assert raw is not None
            channel, sign, rhs = job[0].sides
            which = sides[mine]
            out[mine] = sign[which] * raw[mine, channel[which]] - rhs[which]
        sizes = np.cumsum([t.size for _, t in parts])[:-1]
        return [
            chunk.reshape(t.shape)
            for chunk, (_, t) in zip(np.split(out, sizes), parts, strict=True)
        ]

    t0 = grid[k]
    width = h_norm[k]
    margin = np.concatenate([(job[3] - job[2])[job[4]] for job in jobs])  # M2 h^2 / 8
    peak, peak_t, whole = np.empty(B), np.empty(B), np.empty(B)

    def settle(
        rows: IntArray, times: FloatArray, values: FloatArray
    ) -> tuple[IntArray, FloatArray, FloatArray, FloatArray] | None:
        """Finish the rows' search on sorted evaluations; for those whose maximum fell outside
        the fine cluster, round 2: a cluster around the vertex of the parabola through the
        best point and its neighbours (rows, their times and values, the new times)."""
        best, settled = _settled(times, values, width[rows])
        peak[rows], peak_t[rows], whole[rows] = _finish(
            times, values, best, width[rows], margin[rows]
        )
        again = np.flatnonzero(~settled)
        if not again.size:
            return None
        j = np.clip(best[again], 1, times.shape[1] - 2)
        vertex, _ = _parabola_vertex(*_triple(times[again], values[again], j))
        second = _cluster(vertex, t0[rows[again]], width[rows[again]], phase=0.25)
        return rows[again], times[again], values[again], second

    def finish_second(
        pending: tuple[IntArray, FloatArray, FloatArray, FloatArray], fresh: FloatArray
    ) -> None:
        rows, times, values, second = pending
        times2, values2 = _sorted(
            np.concatenate([times, second], axis=1), np.concatenate([values, fresh], axis=1)
        )
        best2, _ = _settled(times2, values2, width[rows])
        peak[rows], peak_t[rows], whole[rows] = _finish(
            times2, values2, best2, width[rows], margin[rows]
        )

    # a warm start: intervals whose peak was located at the previous call get a cluster
    # around that time, evaluated with the grid; the others a first round of their own
    warm_row = np.full(B, -1)
    warm_times = warm_values = np.zeros((0, _FINE))
    if warm is not None and warm.count:
        key = np.stack([p, owner, seg * (Ns - 1) + k, side], axis=1)
        warm_row, warm_times, warm_values = warm.match(key, jobs, spline)
    hot = np.flatnonzero(warm_row >= 0)
    hot_pending = None
    if hot.size:
        times = np.concatenate(
            [t0[hot, None], warm_times[warm_row[hot]], (t0 + width)[hot, None]], axis=1
        )
        values = np.concatenate(
            [left[hot, None], warm_values[warm_row[hot]], right[hot, None]], axis=1
        )
        hot_pending = settle(hot, *_sorted(times, values))
    # one call for the cold intervals' round 1 and the warm ones' round 2, one more for the
    # cold ones' round 2
    cold = np.flatnonzero(warm_row < 0)
    parts: list[tuple[IntArray, FloatArray]] = []
    if cold.size:
        # round 1: a coarse grid of the interval and a fine cluster around the samples' guess
        guess = np.empty(B)
        first = np.concatenate([[0], np.cumsum([job[4][0].size for job in jobs])])
        for index, job in enumerate(jobs):  # per limit kind
            mine = cold[owner[cold] == index]
            if mine.size:
                local = mine - first[index]
                guess[mine] = _vertex_guess(job[1], tuple(c[local] for c in job[4]), grid)
        coarse = t0[cold, None] + width[cold, None] * np.arange(1, _COARSE) / _COARSE
        inner = np.concatenate([coarse, _cluster(guess[cold], t0[cold], width[cold])], axis=1)
        parts.append((cold, inner))
    if hot_pending is not None:
        parts.append((hot_pending[0], hot_pending[3]))
    if parts:
        fresh = values_at(*parts)
        if hot_pending is not None:
            finish_second(hot_pending, fresh[-1])
        if cold.size:
            times = np.concatenate([t0[cold, None], inner, (t0 + width)[cold, None]], axis=1)
            values = np.concatenate([left[cold, None], fresh[0], right[cold, None]], axis=1)
            cold_pending = settle(cold, *_sorted(times, values))
            if cold_pending is not None:
                finish_second(cold_pending, values_at((cold_pending[0], cold_pending[3]))[0])
    # the unsearched intervals' values, with the searched ones written over them
    result = _unsearched(all_excess, all_ends, all_bound, starts, spline)
    shape = all_ends.shape
    value = result.excess.reshape(shape)
    when = result.time.reshape(shape)
    located = result.located.reshape(shape)
    tight = all_bound.copy()
    column = side + offsets[owner]
    value[p, seg, k, column] = peak
    when[p, seg, k, column] = spline.knot_times[seg] + spline.durations[seg] * peak_t
    located[p, seg, k, column] = True
    tight[p, seg, k, column] = whole
    merged = IntervalPeaks(value, when, located, tight)
    for (limit, _), start, stop in zip(present, offsets[:-1], offsets[1:], strict=True):
        found[limit.kind] = _columns(merged, int(start), int(stop))
    return found


def _columns(peaks: IntervalPeaks, start: int, stop: int) -> IntervalPeaks:
    """One limit's sides, columns ``start:stop`` of peaks of several (each (P, S, Ns - 1,
    columns)), as its own contiguous `IntervalPeaks` of shape (P, I, K)."""
    P = peaks.excess.shape[0]

    def part(values: NDArray[Any]) -> NDArray[Any]:
        return np.ascontiguousarray(values[..., start:stop]).reshape(P, -1, stop - start)

    return IntervalPeaks(
        part(peaks.excess), part(peaks.time), part(peaks.located), part(peaks.bound)
    )


def _cluster(
    centre: FloatArray, t0: FloatArray, width: FloatArray, phase: float = 0.5
) -> FloatArray:
    """`_FINE` points spaced ``d = width / BRACKET_DIVISIONS`` around ``centre``, inside the
    interval ``[t0, t0 + width]``, on the lattice ``t0 + (j + phase) d``; (C, _FINE).

    On a lattice, a trajectory searched again nearby (the polish's next point) is evaluated
    at the same instants, so its located value is the same combination of the dynamics at
    the same times, smooth in the knots while the bracket stays (off the lattice it jittered
    by the parabola's error, ~1e-11 normalised, which stalled SLSQP's line searches). The
    first clusters take ``phase`` 1/2 (never an end sample nor a coarse point, which are
    whole multiples of ``d``), the second 1/4 (never a point of the first).
    """
    first = np.round((centre - t0) / width * BRACKET_DIVISIONS - _FINE / 2.0)
    first = np.clip(first, 0.0, BRACKET_DIVISIONS - _FINE)
    j = first[:, None] + np.arange(_FINE)[None, :] + phase
    return np.asarray(t0[:, None] + width[:, None] * j / BRACKET_DIVISIONS)


def _sorted(times: FloatArray, values: FloatArray) -> tuple[FloatArray, FloatArray]:
    order = np.argsort(times, axis=1, kind="stable")
    return np.take_along_axis(times, order, axis=1), np.take_along_axis(values, order, axis=1)


def _finish(
    times: FloatArray, values: FloatArray, best: IntArray, width: FloatArray, margin: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The located maximum of sorted evaluations, its time, and a bound over the interval.

    The maximum is that of the quartic through the best point and two neighbours on each
    side where they are evenly spaced ``d = h / BRACKET_DIVISIONS`` (a cluster's lattice:
    value error ~``M5 d^5``, so the value barely moves when the best point moves along the
    lattice, which keeps the polish's constraints smooth), else the vertex of the parabola
    through the best point and its two neighbours, or the best point itself at an end of the
    interval. The bound takes every gap between evaluated points with its own interpolation
    error ``M2 gap^2 / 8`` (``margin`` is ``M2 h^2 / 8``).
    """
    rows = np.arange(times.shape[0])
    last = times.shape[1] - 1
    j = np.clip(best, 1, last - 1)
    ta, tb, tc, fa, fb, fc = _triple(times, values, j)
    vertex, concave = _parabola_vertex(ta, tb, tc, fa, fb, fc)
    concave &= (best > 0) & (best < last)
    predicted = _parabola_value(ta, tb, tc, fa, fb, fc, vertex)
    evaluated = values[rows, best]
    take = concave & (predicted > evaluated)
    peak = np.where(take, predicted, evaluated)
    peak_t = np.where(take, vertex, times[rows, best])
    quartic, quartic_t, fitted = _quartic_peak(times, values, best, width)
    fitted &= take & (quartic >= evaluated)
    peak = np.where(fitted, quartic, peak)
    peak_t = np.where(fitted, quartic_t, peak_t)
    gaps = np.diff(times, axis=1) / width[:, None]
    pieces = np.maximum(values[:, :-1], values[:, 1:]) + margin[:, None] * gaps**2
    return peak, peak_t, np.maximum(pieces.max(axis=1), peak)


_QUARTIC = np.linalg.inv(np.vander(np.arange(-2.0, 3.0), 5, increasing=True))
"""Coefficients (lowest first, in u = (t - t_best) / d) of the quartic through u = -2..2."""


def _quartic_peak(
    times: FloatArray, values: FloatArray, best: IntArray, width: FloatArray
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """The maximum of the quartic through the best point and two evenly spaced neighbours on
    each side: its value, its time and whether it applies (the five points evenly spaced
    ``width / BRACKET_DIVISIONS``, the maximum within one spacing of the best point); (C,)."""
    C, R = times.shape
    rows = np.arange(C)
    j = np.clip(best, 2, R - 3)
    window = j[:, None] + np.arange(-2, 3)[None, :]  # (C, 5)
    t = times[rows[:, None], window]
    f = values[rows[:, None], window]
    d = width / BRACKET_DIVISIONS
    even = (np.abs(np.diff(t, axis=1) - d[:, None]) <= 1e-6 * d[:, None]).all(axis=1)
    even &= (best == j) & (R >= 5)
    c = f @ _QUARTIC.T  # (C, 5)
    u = np.zeros(C)
    for _ in range(4):  # Newton on p'(u) = 0 from the best point
        slope = c[:, 1] + 2 * c[:, 2] * u + 3 * c[:, 3] * u**2 + 4 * c[:, 4] * u**3
        curve = 2 * c[:, 2] + 6 * c[:, 3] * u + 12 * c[:, 4] * u**2
        u = u - np.where(curve < 0.0, slope / np.where(curve < 0.0, curve, -1.0), 0.0)
    curve = 2 * c[:, 2] + 6 * c[:, 3] * u + 12 * c[:, 4] * u**2
    value = c[:, 0] + u * (c[:, 1] + u * (c[:, 2] + u * (c[:, 3] + u * c[:, 4])))
    fitted = even & (np.abs(u) <= 1.0) & (curve < 0.0) & np.isfinite(value)
    return value, t[:, 2] + u * d, fitted


def _settled(
    times: FloatArray, values: FloatArray, width: FloatArray
) -> tuple[IntArray, NDArray[np.bool_]]:
    """Best point per row, and whether it is resolved: at an end of the interval (a cluster
    pushed against an end has a point at the end's own time: that counts as the end), or
    with both neighbours at the fine spacing."""
    rows = np.arange(times.shape[0])
    best = np.argmax(values, axis=1)
    last = times.shape[1] - 1
    at_end = (times[rows, best] - times[:, 0] <= _SAME_TIME * width) | (
        times[:, last] - times[rows, best] <= _SAME_TIME * width
    )
    j = np.clip(best, 1, last - 1)
    fine = 1.01 * width / BRACKET_DIVISIONS
    close = (times[rows, j] - times[rows, j - 1] <= fine) & (
        times[rows, j + 1] - times[rows, j] <= fine
    )
    close &= (times[rows, j] > times[rows, j - 1]) & (times[rows, j + 1] > times[rows, j])
    return best, at_end | close


def _triple(
    times: FloatArray, values: FloatArray, j: IntArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    rows = np.arange(times.shape[0])
    return (
        times[rows, j - 1],
        times[rows, j],
        times[rows, j + 1],
        values[rows, j - 1],
        values[rows, j],
        values[rows, j + 1],
    )


def _parabola_value(
    ta: FloatArray,
    tb: FloatArray,
    tc: FloatArray,
    fa: FloatArray,
    fb: FloatArray,
    fc: FloatArray,
    t: FloatArray,
) -> FloatArray:
    """The parabola through three points (distinct times) at t (Lagrange form)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        la = (t - tb) * (t - tc) / ((ta - tb) * (ta - tc))
        lb = (t - ta) * (t - tc) / ((tb - ta) * (tb - tc))
        lc = (t - ta) * (t - tb) / ((tc - ta) * (tc - tb))
        value = fa * la + fb * lb + fc * lc
    return np.asarray(np.where(np.isfinite(value), value, -np.inf))


def _vertex_guess(excess: FloatArray, chosen: tuple[IntArray, ...], grid: FloatArray) -> FloatArray:
    """Where the samples put each chosen interval's maximum: normalised time, shape (B,).

    The maximum in the interval of the cubic through its two end samples and their outer
    neighbours (within the segment; the parabola through three samples at a segment's edge),
    clipped to the interval; its midpoint when neither has a maximum inside.
    """
    p, seg, k, side = chosen
    Ns = grid.size
    middle = 0.5 * (grid[k] + grid[k + 1])
    if Ns < 3:
        return np.asarray(middle)
    centre = np.clip(
        np.where(excess[p, seg, k + 1, side] > excess[p, seg, k, side], k + 1, k), 1, Ns - 2
    )
    fa, fb, fc = (excess[p, seg, centre + d, side] for d in (-1, 0, 1))
    vertex, concave = _parabola_vertex(grid[centre - 1], grid[centre], grid[centre + 1], fa, fb, fc)
    guess = np.where(concave, vertex, middle)
    if Ns >= 4:
        start = np.clip(k - 1, 0, Ns - 4)
        f = np.stack([excess[p, seg, start + d, side] for d in range(4)], axis=1)  # (B, 4)
        h = grid[1] - grid[0]
        # the cubic in u = (t - t_start) / h through the four samples, lowest order first
        c = f @ _CUBIC_THROUGH_FOUR.T  # (B, 4)
        # roots of c1 + 2 c2 u + 3 c3 u^2 with a negative second derivative, in the interval
        a2, a1, a0 = 3.0 * c[:, 3], 2.0 * c[:, 2], c[:, 1]
        disc = a1 * a1 - 4.0 * a2 * a0
        root = np.sqrt(np.maximum(disc, 0.0))
        lo = (k - start).astype(np.float64)
        best = np.full(k.shape, np.nan)
        with np.errstate(divide="ignore", invalid="ignore"):
            for candidate in ((-a1 + root) / (2.0 * a2), (-a1 - root) / (2.0 * a2), -a0 / a1):
                curvature = 2.0 * c[:, 2] + 6.0 * c[:, 3] * candidate
                ok = (disc >= 0.0) & (candidate >= lo) & (candidate <= lo + 1.0) & (curvature < 0.0)
                ok &= np.isfinite(candidate) & np.isnan(best)
                best = np.where(ok, candidate, best)
        cubic = grid[start] + best * h
        guess = np.where(np.isfinite(cubic), cubic, guess)
    return np.asarray(np.clip(guess, grid[k], grid[k + 1]))


def _parabola_vertex(
    ta: FloatArray, tb: FloatArray, tc: FloatArray, fa: FloatArray, fb: FloatArray, fc: FloatArray
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Vertex time of the parabola through three points (any spacing), clipped to [ta, tc],
    and whether it is a maximum (the parabola is concave)."""
    numerator = (tb - ta) ** 2 * (fb - fc) - (tb - tc) ** 2 * (fb - fa)
    denominator = (tb - ta) * (fb - fc) - (tb - tc) * (fb - fa)
    # concave: the second divided difference is negative
    second = (fc - fb) / np.where(tc > tb, tc - tb, 1.0) - (fb - fa) / np.where(
        tb > ta, tb - ta, 1.0
    )
    concave = (second < 0.0) & (denominator != 0.0) & (tc > tb) & (tb > ta)
    vertex = tb - 0.5 * numerator / np.where(concave, denominator, 1.0)
    return np.clip(np.where(concave, vertex, tb), ta, tc), concave


def _unsearched(
    excess: FloatArray, ends: FloatArray, bound: FloatArray, starts: FloatArray, spline: KnotSpline
) -> IntervalPeaks:
    """Intervals judged by their larger end sample (covered by ``bound``); (P, S, Ns-1, K)."""
    P, _, _, K = ends.shape
    h = spline.durations[:, None] * np.diff(spline.normalised_grid)[None, :]  # (S, Ns-1)
    later = excess[:, :, 1:] > excess[:, :, :-1]
    time = starts[None, :, :, None] + np.where(later, h[None, :, :, None], 0.0)
    return IntervalPeaks(
        excess=ends.reshape(P, -1, K),
        time=time.reshape(P, -1, K),
        located=np.zeros((P, ends.shape[1] * ends.shape[2], K), dtype=bool),
        bound=bound.reshape(P, -1, K),
    )


@dataclass(frozen=True)
class _Frozen:
    """The located peaks of one limit of a reference motion, as `frozen_peaks` reads them.

    Attributes:
        interval, side: interval (segment-major) and side of each located peak, (L,) each.
        segment, sample: its segment and the interval's first sample, (L,) each.
        t: its normalised time in the segment, (L,).
        end: the grid sample it is at (an end of its interval), or -1 between samples, (L,).
    """

    interval: IntArray
    side: IntArray
    segment: IntArray
    sample: IntArray
    t: FloatArray
    end: IntArray

    @staticmethod
    def of(found: IntervalPeaks, spline: KnotSpline) -> _Frozen:
        Ns = spline.samples_per_segment
        interval, side = np.nonzero(found.located[0])
        interval, side = interval.astype(np.int64), side.astype(np.int64)
        segment, sample = np.divmod(interval, Ns - 1)
        t = (found.time[0, interval, side] - spline.knot_times[segment]) / spline.durations[segment]
        t = np.clip(t, 0.0, 1.0)
        grid = spline.normalised_grid
        width = grid[sample + 1] - grid[sample]
        end = np.where(
            np.abs(t - grid[sample]) <= _SAME_TIME * width,
            sample,
            np.where(np.abs(grid[sample + 1] - t) <= _SAME_TIME * width, sample + 1, -1),
        )
        return _Frozen(interval, side, segment, sample, t, end)

    @property
    def between(self) -> NDArray[np.bool_]:
        """Which peaks lie between samples (the only ones read at points of their own)."""
        return np.asarray(self.end < 0)


def frozen_entries(
    limits: tuple[Limit, ...], reference: Mapping[str, IntervalPeaks], spline: KnotSpline
) -> list[_Frozen]:
    """The located peaks of ``reference`` per limit it has, as `frozen_points` and
    `frozen_peaks` read them (computed once for both)."""
    return [
        _Frozen.of(reference[limit.kind], spline) for limit in limits if limit.kind in reference
    ]


def frozen_points(
    limits: tuple[Limit, ...],
    reference: Mapping[str, IntervalPeaks],
    population: int,
    spline: KnotSpline,
    entries: list[_Frozen] | None = None,
) -> PointQuery:
    """The points `frozen_peaks` reads: every located peak of ``reference`` (a motion of one
    trajectory) between samples (one at a sample reads the grid), for each of
    ``population`` trajectories, trajectory-major. ``entries``: `frozen_entries`, if made."""
    if entries is None:
        entries = frozen_entries(limits, reference, spline)
    keep = [entry.between for entry in entries]
    empty = np.zeros(0, dtype=np.int64)
    seg = np.concatenate([e.segment[k] for e, k in zip(entries, keep, strict=True)] or [empty])
    sample = np.concatenate([e.sample[k] for e, k in zip(entries, keep, strict=True)] or [empty])
    t = np.concatenate([e.t[k] for e, k in zip(entries, keep, strict=True)] or [np.zeros(0)])
    count = t.size
    return (
        np.repeat(np.arange(population, dtype=np.int64), count),
        np.tile(seg, population),
        np.tile(sample, population),
        np.tile(t, population),
    )


def frozen_peaks(
    limits: tuple[Limit, ...],
    reference: Mapping[str, IntervalPeaks],
    motion: SampledMotion,
    spline: KnotSpline,
    points: PointMotion | None,
    entries: list[_Frozen] | None = None,
) -> dict[str, IntervalPeaks]:
    """Every motion's interval values at the peak times located for one reference motion.

    For finite differences around a reference point: an interval maximum located at time
    ``t*`` there is read at that same ``t*`` for every motion (at the grid sample when
    ``t*`` is one, as the search itself reads it), the rest at their larger end sample. By
    the envelope theorem the derivative of a maximum is the derivative at its argmax, so
    central differences of these values are those of the true maxima to second order, at no
    search per motion.

    Args:
        limits: the dynamic limits of ``reference``.
        reference: `interval_peaks` of one motion (population 1).
        motion: the grid motion of P trajectories near it.
        spline: the problem's spline.
        points: the dynamics at `frozen_points` of ``motion`` (None when there are none).
        entries: `frozen_entries` of ``reference``, if already made.

    Returns:
        per limit kind, `IntervalPeaks` whose ``bound`` is ``+inf`` and whose times and
        located flags are the reference's (read-only views): these values are for
        derivatives, never a verdict on feasibility.
    """
    P, Ns = motion.population, spline.samples_per_segment
    present = [limit for limit in limits if limit.kind in reference]
    if entries is None:
        entries = frozen_entries(limits, reference, spline)
    count = sum(int(entry.between.sum()) for entry in entries)
    found: dict[str, IntervalPeaks] = {}
    offset = 0
    for limit, entry in zip(present, entries, strict=True):
        values = limit.source(motion)
        if values is None:
            continue
        # values only (no coverage bound): a frozen motion is for derivatives, not a verdict
        excess = _side_values(limit, values).reshape(P, spline.n_segments, Ns, -1)
        value = np.maximum(excess[:, :, :-1], excess[:, :, 1:]).reshape(P, -1, excess.shape[-1])
        interval, side = entry.interval, entry.side
        if interval.size:
            at_sample = ~entry.between
            value[:, interval[at_sample], side[at_sample]] = excess[
                :, entry.segment[at_sample], entry.end[at_sample], side[at_sample]
            ]
            between = np.flatnonzero(entry.between)
            if between.size:
                assert points is not None
                raw = point_values(limit.kind, points)
                assert raw is not None
                channel, sign, rhs = limit.sides
                columns = (
                    np.arange(P)[:, None] * count + offset + np.arange(between.size)[None, :]
                ).ravel()
                which = np.tile(side[between], P)
                read = sign[which] * raw[columns, channel[which]] - rhs[which]
                value[:, interval[between], side[between]] = read.reshape(P, between.size)
            offset += between.size
        # the reference's times and located flags stand for every motion's
        shape = value.shape
        found[limit.kind] = IntervalPeaks(
            value,
            np.broadcast_to(reference[limit.kind].time[:1], shape),
            np.broadcast_to(reference[limit.kind].located[:1], shape),
            np.broadcast_to(np.inf, shape),
        )
    return found
