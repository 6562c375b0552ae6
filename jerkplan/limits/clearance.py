"""The clearance limit: distances between the robot's stand-ins and what it must not touch.

The quantity is, per category of `jerkplan.robot.clearance.CATEGORIES` (one channel each),
the smallest signed distance (m) over the category's pairs; the limit is a lower bound.

Between samples it holds by a speed bound. Over a sample interval of length ``h`` of segment
``i``, each pair's distance changes no faster than ``L = sum_j reach_j max |qd_j|``
(`ClearanceGeometry.speed_bound`, the joint speeds bounded per segment from the samples,
`jerkplan.trajectory.extremes.sampled_bounds`), so with ``d0``, ``d1`` at its ends

    min over the interval >= min(d0, d1, (d0 + d1 - L h) / 2),

a rigorous lower bound. Where that bound falls below the threshold (the required clearance;
for the exact rules, plus `BAND`) and is more than the
tolerance below the interval's smallest evaluated distance, the interval is split into
`SPLIT` parts, the distance evaluated at the new points and each part bounded the same way,
until every part is within the tolerance of its own evaluated distances or above the
threshold (branch and bound). The interval's minimum is then its smallest part bound: never
above the true minimum, and within the tolerance of it where it matters.

`interval_minima` does this for P trajectories at once (every flagged interval of every pair
in one vectorised evaluation per level); `frozen_clearance` reads, for the finite differences
of the polish, the distances of perturbed knots at the instants and pairs located for the
centre (the envelope theorem makes that the derivative of the minimum).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.limits.clearance_base import BasePoses
from jerkplan.limits.contract import Limit
from jerkplan.limits.intervals import IntervalPeaks
from jerkplan.limits.motion import SampledMotion
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.clearance import CATEGORIES, BasePose, ClearanceGeometry
from jerkplan.trajectory.extremes import sampled_bounds
from jerkplan.trajectory.spline import KnotSpline, derivative_basis

IntArray = NDArray[np.int64]

SPLIT = 4
"""Parts an interval is split into per level of the search."""

MAX_LEVELS = 40
"""Levels of splitting at most (each divides the parts' length by `SPLIT`)."""

MAX_PARTS = 200_000
"""Parts searched per level at most; beyond, the parts' bounds are kept as they are."""

EXACT_TOLERANCE = 1e-4
"""m: how far below the true minimum the exact rules' minimum may be."""

SCREEN_TOLERANCE = 1e-3
"""m: the same for the GA's screen (cheaper, still a lower bound)."""

SCREEN_LEVELS = 2
"""Levels of splitting the screen searches at most (parts of 1/16 of an interval: its bound
is then at most ``L h / 32`` below the minimum, about a millimetre on the UR5)."""

BAND = 0.03
"""m: the exact rules search intervals whose end-sample bound is up to this above the
requirement (about the largest gap between that bound and the minimum on a UR5 interval)."""

CUTOFF_MARGIN = 0.1
"""m: box pairs farther than the largest required clearance plus this are bounded cheaply
(`ClearanceGeometry.distances` ``cutoff``) on the screen's samples."""


@dataclass(frozen=True)
class ClearanceMinima:
    """Per trajectory, sample interval and pair, the distance's minimum (P, I, C each), m.

    Attributes:
        lower: a lower bound of the minimum over the interval (module docstring).
        coarse: the bound from the interval's end samples alone.
        value: the smallest distance evaluated in the interval (at least the minimum).
        t: normalised time in the segment where ``value`` is.
        refined: whether the interval was split.
        samples: (P, N, C), the distances at the grid samples.
    """

    lower: FloatArray
    coarse: FloatArray
    value: FloatArray
    t: FloatArray
    refined: NDArray[np.bool_]
    samples: FloatArray


def configurations(
    spline: KnotSpline, X: FloatArray, rows: IntArray, segment: IntArray, t: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Joint positions and velocities of trajectories ``rows`` of ``X`` (P, D) in ``segment``
    at normalised times ``t`` (each (B,)): shapes (B, n), rad and rad/s."""
    c = spline.coefficients(X)[rows, segment]  # (B, n, 6)
    q = np.einsum("bk,bjk->bj", derivative_basis(t, 0), c)
    qd = np.einsum("bk,bjk->bj", derivative_basis(t, 1), c) / spline.durations[segment][:, None]
    return np.asarray(q), np.asarray(qd)


def accelerations(
    spline: KnotSpline, X: FloatArray, rows: IntArray, segment: IntArray, t: FloatArray
) -> FloatArray:
    """Joint accelerations (B, n), rad/s^2, at the instants of `configurations`."""
    c = spline.coefficients(X)[rows, segment]
    qdd = (
        np.einsum("bk,bjk->bj", derivative_basis(t, 2), c) / spline.durations[segment][:, None] ** 2
    )
    return np.asarray(qdd)


def _point_pose(
    geometry: ClearanceGeometry,
    poses: BasePoses | None,
    spline: KnotSpline,
    X: FloatArray,
    rows: IntArray,
    segment: IntArray,
    t: FloatArray,
    q: FloatArray,
    qd: FloatArray,
    pairs: IntArray,
) -> BasePose | None:
    """The base's pose at B points for inertial zones (`BasePoses.at`), only where the
    point's pair has one (the others read no pose: identity there); None without them."""
    if poses is None:
        return None
    B = q.shape[0]
    R = np.broadcast_to(np.eye(3), (B, 3, 3)).copy()
    origin = np.zeros((B, 3))
    need = geometry.inertial[pairs]
    if need.any():
        qdd = accelerations(spline, X, rows[need], segment[need], t[need])
        R[need], origin[need] = poses.at(rows[need], segment[need], t[need], q[need], qd[need], qdd)
    return R, origin


def interval_minima(
    geometry: ClearanceGeometry,
    spline: KnotSpline,
    X: FloatArray,
    samples: FloatArray,
    required: FloatArray,
    tolerance: float,
    worst: bool,
    cutoff: float | None,
    poses: BasePoses | None = None,
) -> ClearanceMinima:
    """Every pair's minimum over every sample interval of P trajectories (module docstring).

    Args:
        X: (P, D) knots; samples: (P, 4, S, Ns, n), ``spline.samples(X)``.
        required: (C,), m, each pair's required clearance (-inf: none).
        tolerance: m, the search stops within this of the minimum.
        worst: the exact rules' search: up to `MAX_LEVELS` levels, on every interval
            whose bound is within `BAND` above the requirement too (their minimum is then
            within the tolerance of the true one wherever the limit can bind, so the
            polish sees the true constraint); False (the screen): `SCREEN_LEVELS` levels,
            only where the bound is below the requirement.
        cutoff: passed to `ClearanceGeometry.distances` for the grid samples.
        poses: the base's poses along the trajectories, for inertial zones (None: none).
    """
    P, _, S, Ns, n = samples.shape
    C = geometry.count
    q = samples[:, 0].reshape(-1, n)
    base = None if poses is None else poses.grid()
    d, _, _ = geometry.distances(q, cutoff=cutoff, base=base)
    d = d.reshape(P, S, Ns, C)
    low, high = sampled_bounds(spline, X, samples, 1)
    top = np.maximum(np.abs(low), np.abs(high))  # (P, S, n), rad/s over each segment
    low, high = sampled_bounds(spline, X, samples, 2)
    accel = np.maximum(np.abs(low), np.abs(high))  # (P, S, n), rad/s^2
    grid = spline.normalised_grid
    h = spline.durations[:, None] * np.diff(grid)[None, :]  # (S, Ns-1)
    qd = np.abs(samples[:, 1])  # (P, S, Ns, n)
    joint_speed = np.minimum(
        top[:, :, None, :],
        0.5 * (qd[:, :, :-1] + qd[:, :, 1:] + accel[:, :, None, :] * h[None, :, :, None]),
    )  # (P, S, Ns-1, n): |qd| over each interval
    speed = geometry.speed_bound(joint_speed)  # (P, S, Ns-1, C)
    d0, d1 = d[:, :, :-1], d[:, :, 1:]
    coarse = np.minimum(np.minimum(d0, d1), 0.5 * (d0 + d1 - speed * h[None, :, :, None]))
    value = np.minimum(d0, d1)
    t = np.where(d0 <= d1, grid[None, None, :-1, None], grid[None, None, 1:, None])
    t = np.broadcast_to(t, value.shape).copy()
    lower = coarse.copy()
    threshold = np.broadcast_to(required + (BAND if worst else 0.0), (P, C)).copy()
    # an interval's category minimum is below each pair's smallest evaluated distance there:
    # a pair whose bound is above it cannot be the minimum
    floor = np.full(value.shape, np.inf)
    for k in range(len(CATEGORIES)):
        mine = geometry.category == k
        if mine.any():
            floor[..., mine] = value[..., mine].min(axis=-1, keepdims=True)
    cap = np.minimum(threshold[:, None, None, :], floor - tolerance)
    # an interval already broken at a sample is bounded by its end samples alone
    flagged = (coarse < cap) & (floor >= required)
    refined = flagged.copy()
    if flagged.any():
        _search(
            geometry,
            spline,
            X,
            samples,
            accel,
            speed,
            flagged,
            d,
            threshold,
            tolerance,
            MAX_LEVELS if worst else SCREEN_LEVELS,
            lower,
            value,
            t,
            poses,
        )
    return ClearanceMinima(
        lower=lower.reshape(P, -1, C),
        coarse=coarse.reshape(P, -1, C),
        value=value.reshape(P, -1, C),
        t=t.reshape(P, -1, C),
        refined=refined.reshape(P, -1, C),
        samples=d.reshape(P, -1, C),
    )


def _search(
    geometry: ClearanceGeometry,
    spline: KnotSpline,
    X: FloatArray,
    samples: FloatArray,
    accel: FloatArray,
    speed: FloatArray,
    flagged: NDArray[np.bool_],
    d: FloatArray,
    threshold: FloatArray,
    tolerance: float,
    levels: int,
    lower: FloatArray,
    value: FloatArray,
    t: FloatArray,
    poses: BasePoses | None = None,
) -> None:
    """Branch and bound on the flagged intervals (P, S, Ns-1, C), updating ``lower``,
    ``value`` and ``t`` (same shape) in place.

    ``accel`` (P, S, n) bounds |qdd| per segment, ``speed`` (P, S, Ns-1, C) the pairs' rates
    over the intervals. A part's rate is the smaller of its parent's and the one from its
    own ends' joint speeds, ``reach . (|qd_a| + |qd_b| + A w) / 2``: never above the
    parent's, so a finer split never lowers a bound, and near a standstill it vanishes."""
    grid = spline.normalised_grid
    p, s, i, c = np.nonzero(flagged)
    entry = np.ravel_multi_index((p, s, i, c), flagged.shape)
    flat_lower, flat_value, flat_t = lower.reshape(-1), value.reshape(-1), t.reshape(-1)
    flat_lower[entry] = np.inf  # the minimum over the parts' final bounds
    ta, tb = grid[i], grid[i + 1]
    da, db = d[p, s, i, c], d[p, s, i + 1, c]
    qa, qb = np.abs(samples[p, 1, s, i]), np.abs(samples[p, 1, s, i + 1])  # (L, n)
    rate = speed[p, s, i, c] * spline.durations[s]  # distance per unit normalised time
    reach = geometry.reach
    thr = threshold[p, c]
    fractions = np.arange(1, SPLIT) / SPLIT
    for _ in range(levels):
        width = tb - ta
        tm = ta[:, None] + width[:, None] * fractions[None, :]  # (L, SPLIT-1)
        L = ta.size
        rows = np.repeat(p, SPLIT - 1)
        segments, times, cs = np.repeat(s, SPLIT - 1), tm.reshape(-1), np.repeat(c, SPLIT - 1)
        q, qd = configurations(spline, X, rows, segments, times)
        base = _point_pose(geometry, poses, spline, X, rows, segments, times, q, qd, cs)
        dm, _, _ = geometry.distances(q, cs, base=base)
        dm = dm.reshape(L, SPLIT - 1)
        n = q.shape[1]
        speeds = np.concatenate(
            [qa[:, None], np.abs(qd).reshape(L, SPLIT - 1, n), qb[:, None]], axis=1
        )
        # the entries' smallest evaluated distances, and where
        best = np.argmin(dm, axis=1)
        found = dm[np.arange(L), best]
        order = np.argsort(found, kind="stable")[::-1]  # smallest written last
        better = found[order] < flat_value[entry[order]]
        chosen = order[better]
        flat_value[entry[chosen]] = found[chosen]
        flat_t[entry[chosen]] = tm[chosen, best[chosen]]
        ends = np.concatenate([ta[:, None], tm, tb[:, None]], axis=1)  # (L, SPLIT+1)
        values = np.concatenate([da[:, None], dm, db[:, None]], axis=1)
        pa, pb = ends[:, :-1].reshape(-1), ends[:, 1:].reshape(-1)
        va, vb = values[:, :-1].reshape(-1), values[:, 1:].reshape(-1)
        w = np.repeat(width / SPLIT, SPLIT)
        sa, sb = speeds[:, :-1].reshape(-1, n), speeds[:, 1:].reshape(-1, n)
        part_p, part_s, part_c = np.repeat(p, SPLIT), np.repeat(s, SPLIT), np.repeat(c, SPLIT)
        T = spline.durations[part_s]
        own = np.einsum(
            "bj,bj->b", 0.5 * (sa + sb + accel[part_p, part_s] * (w * T)[:, None]), reach[part_c]
        )
        part_rate = np.minimum(np.repeat(rate, SPLIT), own * T)
        bound = np.minimum(np.minimum(va, vb), 0.5 * (va + vb - part_rate * w))
        part_entry = np.repeat(entry, SPLIT)
        part_thr = np.repeat(thr, SPLIT)
        more = (bound < part_thr) & (bound < flat_value[part_entry] - tolerance)
        done = ~more
        np.minimum.at(flat_lower, part_entry[done], bound[done])
        if not more.any():
            return
        keep = np.flatnonzero(more)
        if keep.size > MAX_PARTS:
            np.minimum.at(flat_lower, part_entry[keep], bound[keep])
            return
        index = keep // SPLIT
        p, s, c = p[index], s[index], c[index]
        entry, thr, rate = entry[index], thr[index], part_rate[keep]
        ta, tb, da, db = pa[keep], pb[keep], va[keep], vb[keep]
        qa, qb = sa[keep], sb[keep]
    np.minimum.at(
        flat_lower, entry, np.minimum(np.minimum(da, db), 0.5 * (da + db - rate * (tb - ta)))
    )


def required_per_pair(
    geometry: ClearanceGeometry, required: tuple[float, float, float]
) -> FloatArray:
    """Each pair's required clearance, (C,), m, from its category's."""
    return np.asarray(required, dtype=np.float64)[geometry.category]


def category_reduce(
    geometry: ClearanceGeometry, values: FloatArray, channels: IntArray
) -> tuple[FloatArray, IntArray]:
    """The smallest of ``values`` (..., C) over each channel's pairs: (..., K), and which pair."""
    out = np.full((*values.shape[:-1], channels.size), np.inf)
    which = np.zeros((*values.shape[:-1], channels.size), dtype=np.int64)
    for k, category in enumerate(channels):
        mine = np.flatnonzero(geometry.category == category)
        if mine.size == 0:
            continue
        local = np.argmin(values[..., mine], axis=-1)
        which[..., k] = mine[local]
        out[..., k] = np.take_along_axis(values[..., mine], local[..., None], axis=-1)[..., 0]
    return out, which


class ClearanceJudge:
    """The clearance limit of one problem: grid values, interval peaks and frozen peaks.

    Keeps the minima of the last few motions it judged (by their samples array), so that the
    limit's grid source and its peaks share one evaluation.
    """

    def __init__(
        self, problem: Problem, geometry: ClearanceGeometry, required: tuple[float, float, float]
    ) -> None:
        self.problem = problem
        self.geometry = geometry
        self.required = np.asarray(required, dtype=np.float64)
        self.pair_required = required_per_pair(geometry, required)
        present = [k for k in range(len(CATEGORIES)) if (geometry.category == k).any()]
        self.channels = np.array(
            [k for k in present if np.isfinite(self.required[k])], dtype=np.int64
        )
        self._memo: list[tuple[weakref.ref[FloatArray], tuple[float, bool], ClearanceMinima]] = []

    def poses(self, samples: FloatArray) -> BasePoses | None:
        """The base's poses along the motion with ``samples`` when a pair has an inertial
        zone, else None."""
        if not self.geometry.inertial.any():
            return None
        return BasePoses(self.problem, samples)

    def minima(
        self, X: FloatArray, samples: FloatArray, tolerance: float, worst: bool
    ) -> ClearanceMinima:
        """`interval_minima` of the motion of ``X`` (P, D) with ``samples``, memoised."""
        key = (tolerance, worst)
        for ref, k, found in self._memo:
            if ref() is samples and k == key:
                return found
        cutoff = (
            None if worst else float(self.required[self.channels].max(initial=0.0) + CUTOFF_MARGIN)
        )
        found = interval_minima(
            self.geometry,
            self.problem.spline,
            X,
            samples,
            self.pair_required,
            tolerance,
            worst,
            cutoff,
            self.poses(samples),
        )
        self._memo.append((weakref.ref(samples), key, found))
        del self._memo[:-4]
        return found

    def grid_values(self, X: FloatArray, samples: FloatArray) -> FloatArray:
        """Each category's smallest distance at every grid sample, (P, N, 3), m (inf: none)."""
        every = np.arange(len(CATEGORIES), dtype=np.int64)
        for ref, _, found in reversed(self._memo):
            if ref() is samples:
                return category_reduce(self.geometry, found.samples, every)[0]
        P, _, S, Ns, n = samples.shape
        poses = self.poses(samples)
        base = None if poses is None else poses.grid()
        d, _, _ = self.geometry.distances(samples[:, 0].reshape(-1, n), base=base)
        return category_reduce(self.geometry, d.reshape(P, S * Ns, -1), every)[0]

    def peaks(
        self, X: FloatArray, samples: FloatArray, tolerance: float, worst: bool
    ) -> tuple[IntervalPeaks, ClearanceMinima, IntArray]:
        """The limit's `IntervalPeaks` (P, I, K): excess ``required - minimum`` per channel,
        with the minimising pair (P, I, K)."""
        found = self.minima(X, samples, tolerance, worst)
        lower, pair = category_reduce(self.geometry, found.lower, self.channels)
        coarse, _ = category_reduce(self.geometry, found.coarse, self.channels)
        required = self.required[self.channels]
        spline = self.problem.spline
        Ns = spline.samples_per_segment
        segment = np.arange(lower.shape[1]) // (Ns - 1)
        t = np.take_along_axis(found.t, pair, axis=-1)
        time = (
            spline.knot_times[segment][None, :, None] + spline.durations[segment][None, :, None] * t
        )
        located = np.take_along_axis(found.refined, pair, axis=-1)
        peaks = IntervalPeaks(
            excess=required - lower,
            time=time,
            located=located,
            bound=required - coarse,
        )
        return peaks, found, pair

    def frozen(
        self, X: FloatArray, centre: ClearanceMinima, pair: IntArray, excess: FloatArray
    ) -> IntervalPeaks:
        """Peaks of every row of ``X`` (R, D) read at the centre's (row 0's) minimising pairs
        and instants: ``excess`` (I, K) of the centre plus the change of those distances."""
        spline = self.problem.spline
        R = X.shape[0]
        intervals, K = pair.shape[1], pair.shape[2]
        Ns = spline.samples_per_segment
        segment = np.broadcast_to((np.arange(intervals) // (Ns - 1))[:, None], (intervals, K))
        t = np.take_along_axis(centre.t[:1], pair[:1], axis=-1)[0]  # (I, K)
        rows = np.repeat(np.arange(R), intervals * K)
        seg = np.tile(segment.reshape(-1), R)
        tt = np.tile(t.reshape(-1), R)
        pp = np.tile(pair[0].reshape(-1), R)
        q, qd = configurations(spline, X, rows, seg, tt)
        poses = self.poses(spline.samples(X))
        base = _point_pose(self.geometry, poses, spline, X, rows, seg, tt, q, qd, pp)
        dist, _, _ = self.geometry.distances(q, pp, base=base)
        dist = dist.reshape(R, intervals, K)
        value = excess[None] - (dist - dist[:1])
        time = spline.knot_times[segment] + spline.durations[segment] * t
        return IntervalPeaks(
            excess=value,
            time=np.broadcast_to(time, value.shape).copy(),
            located=np.ones(value.shape, dtype=bool),
            bound=np.full(value.shape, np.inf),
        )


def clearance_limit(problem: Problem) -> tuple[Limit, ClearanceJudge | None]:
    """The problem's clearance `Limit` (3 channels: `CATEGORIES`, a lower bound each) and its
    judge; an unset limit and None without ``limits.clearance``."""
    required = problem.limits.clearance
    geometry = problem.clearance
    if required is None or geometry is None:
        unset = np.full(len(CATEGORIES), -np.inf)
        limit = Limit(
            "clearance",
            "clearance",
            "m",
            unset,
            -unset,
            np.ones(len(CATEGORIES)),
            _nothing,
            None,
            True,
        )
        return limit, None
    judge = ClearanceJudge(problem, geometry, required)
    lower = np.full(len(CATEGORIES), -np.inf)
    lower[judge.channels] = judge.required[judge.channels]
    scale = np.maximum(np.where(np.isfinite(lower), lower, 1.0), SCALE_FLOOR)

    def source(motion: SampledMotion) -> FloatArray:
        return judge.grid_values(motion.x, motion.samples)

    limit = Limit(
        "clearance",
        "clearance",
        "m",
        lower,
        np.full(len(CATEGORIES), np.inf),
        scale,
        source,
        None,
        True,
    )
    return limit, judge


SCALE_FLOOR = 0.01
"""m: the normalisation of a clearance violation is the required clearance, at least this."""


def _nothing(motion: SampledMotion) -> FloatArray | None:
    return None
