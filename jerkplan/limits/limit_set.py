"""Every limit of one problem, and the measures the GA, the report, the LP and the polish share.

Limits hold in continuous time, not only at the samples (docs/method.md section 5). A
`LimitSet` judges motions at one *resolution*:

- ``exact`` (the default; the polish, the certificate, the report): q, v, a and jerk by the
  exact extremes of their polynomials; torque and base quantities per sample interval, with
  the interval's maximum located on the exact dynamics wherever the samples allow it to come
  near the bound (`jerkplan.limits.peaks`);
- ``screen`` (the GA): every limit by a bound from the samples alone, per segment the largest
  sample plus ``M2 h^2 / 8`` (`jerkplan.limits.peaks.screen_bounds`), which costs little more
  than the samples and is not below the exact or located maximum, so a point the GA calls
  feasible is feasible for the polish too;
- ``grid``: at the grid samples only (what jerkplan did before; kept for comparisons).

`sample_grid_only` makes every `LimitSet` built inside it judge at ``grid`` resolution
whatever it was asked for: a benchmark's switch (``bench/bench_continuous.py`` measures what
the continuous-time rule costs a whole solve against the sample-grid rule, in one run); the
command line does not expose it, and nothing the CLI reports is judged that way.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, replace
from functools import partial
from typing import Literal, get_args

import numpy as np
from numpy.typing import NDArray

from jerkplan.limits.contract import Limit
from jerkplan.limits.intervals import IntervalPeaks
from jerkplan.limits.motion import (
    MotionSampler,
    PointMotion,
    SampledMotion,
    base_attitude,
    base_force,
    base_moment,
    joint_torque,
)
from jerkplan.limits.peaks import (
    IntArray,
    PeakSearch,
    WarmStart,
    frozen_entries,
    frozen_peaks,
    frozen_points,
    interval_peaks,
    screen_bounds,
)
from jerkplan.problem.model import FloatArray, JointBounds, Limits, Problem

LIMIT_KINDS: tuple[str, ...] = (
    "q",
    "v",
    "a",
    "tau",
    "base_force",
    "base_moment",
    "base_attitude",
    "jerk",
)
"""Order of the limit kinds in every (P, K) margin or violation array."""

FEASIBILITY_TOLERANCE = 1e-9
"""Largest normalised violation counted as met: round-off on a limit the optimum touches."""

_WARM_POPULATION = 8
"""Up to this many trajectories at once start from the last single one's peaks."""

_RECENT = 16
"""Located peaks of this many recent trajectories (of small batches) are kept for `linearise`."""

Resolution = Literal["exact", "screen", "grid"]
"""How a `LimitSet` judges a motion between its samples (see the module docstring)."""

_JudgementKey = tuple[str, str, bool, bool, bool, bytes]
"""A cold judgement's key in `Problem.judgements`: resolution, search, the sampler's
dynamics, attitude and attitude error flags, the knots' bytes."""

_GRID_ONLY: ContextVar[bool] = ContextVar("jerkplan_sample_grid_only", default=False)


@contextmanager
def sample_grid_only() -> Iterator[None]:
    """Every `LimitSet` built inside judges at the grid samples only (``grid`` resolution).

    For benchmarks that compare the continuous-time rule with the sample-grid rule in one run
    (module docstring); not a user setting.
    """
    token = _GRID_ONLY.set(True)
    try:
        yield
    finally:
        _GRID_ONLY.reset(token)


def _first_error(motion: SampledMotion) -> FloatArray | None:
    """The first trajectory's attitude error estimate, (S, Ns), or None."""
    error = motion.base_attitude_error
    return None if error is None else error[0]


def _kinematic(order: int, motion: SampledMotion) -> FloatArray:
    return motion.kinematic(order)


def problem_limits(limits: Limits) -> tuple[Limit, ...]:
    """One `Limit` per kind of `LIMIT_KINDS`, in that order, set or not."""
    unset = np.full(limits.q.lower.shape, np.inf)
    jerk = limits.jerk if limits.jerk is not None else JointBounds(-unset, unset)
    return (
        Limit.of_joints("q", "position", "rad", limits.q, partial(_kinematic, 0), order=0),
        Limit.of_joints("v", "velocity", "rad/s", limits.v, partial(_kinematic, 1), order=1),
        Limit.of_joints("a", "acceleration", "rad/s^2", limits.a, partial(_kinematic, 2), order=2),
        Limit.of_joints("tau", "torque", "N m", limits.tau, joint_torque),
        Limit.of_norm("base_force", "base force", "N", limits.base_force, base_force),
        Limit.of_norm("base_moment", "base moment", "N m", limits.base_moment, base_moment),
        Limit.of_norm("base_attitude", "base attitude", "rad", limits.base_attitude, base_attitude),
        Limit.of_joints("jerk", "jerk", "rad/s^3", jerk, partial(_kinematic, 3), order=3),
    )


@dataclass(frozen=True)
class Linearisation:
    """Normalised constraints ``g(x) <= 0`` of some limits around one ``x``, by central differences.

    Attributes:
        values: g(x), shape (C,).
        jacobian: dg/dx, shape (C, D).
        curvature: |d2g/dx_d^2| per direction, shape (C, D), for second-order back-offs.
    """

    values: FloatArray
    jacobian: FloatArray
    curvature: FloatArray


class LimitSet:
    """The limits of one problem, with the motion sampler they need.

    Args:
        problem: the problem.
        resolution: how motions are judged between samples (module docstring).
        search: at ``exact`` resolution, which maxima of the dynamic limits are located
            (`jerkplan.limits.peaks.PeakSearch`): ``every`` side's own (`Limit.peak` exact
            for every side, as peak objectives want), each limit's ``worst`` (its margin and
            worst instant, what the report says), or only what can come ``near`` a limit
            (feasibility, the polish). With ``near`` an affine limit no segment can reach is
            met by rigorous sample bounds without solving for its extremes
            (`SampledMotion.near_only`), and the attitude carries its integration error
            estimate (as at ``screen`` resolution), so that a point this set calls feasible
            meets the report's error-controlled attitude.

    Attributes:
        problem: the problem.
        resolution: ``exact``, ``screen`` or ``grid``.
        search: ``near``, ``worst`` or ``every`` (``exact`` resolution only).
        limits: one `Limit` per kind of `LIMIT_KINDS`, in that order.
        active: the limits that are set.
        dynamic: the set limits whose quantity is not affine in the knots.
        affine: the set limits whose quantity is affine in the knots (the LP's rows).
    """

    def __init__(
        self, problem: Problem, resolution: Resolution = "exact", *, search: PeakSearch = "every"
    ) -> None:
        self.problem = problem
        self.resolution: Resolution = "grid" if _GRID_ONLY.get() else resolution
        resolution = self.resolution
        if search not in get_args(PeakSearch):
            raise ValueError(f"search must be one of {get_args(PeakSearch)}, not {search!r}")
        self.search: PeakSearch = search
        near = resolution == "exact" and search == "near"
        self.limits = problem_limits(problem.limits)
        self.active = tuple(limit for limit in self.limits if limit.is_set)
        self.dynamic = tuple(limit for limit in self.active if not limit.affine)
        self.affine = tuple(limit for limit in self.active if limit.affine)
        kinds = {limit.kind for limit in self.dynamic}
        self.sampler = MotionSampler(
            problem,
            dynamics=bool(self.dynamic),
            attitude="base_attitude" in kinds,
            extremes=tuple(
                limit.order
                for limit in self.affine
                if resolution == "exact" and limit.order is not None
            ),
            # the verdicts the polish and the GA act on take the grid integration's error
            # into account, so that the report's error-controlled attitude agrees with them;
            # the quantity itself (the report's value, peak objectives) is the grid's
            attitude_error=resolution == "screen" or near,
        )
        self._last: tuple[FloatArray, SampledMotion] | None = None
        self._warm: WarmStart | None = None
        # per recent trajectory: its located peaks and its attitude error estimate (S, Ns)
        self._recent: dict[bytes, tuple[Mapping[str, IntervalPeaks], FloatArray | None]] = {}
        self._around = False

    def motion(self, X: FloatArray) -> SampledMotion:
        """The motion of decision vectors ``X`` (P, D), judged at this set's resolution.

        ``exact`` and ``screen`` motions carry the exact polynomial extremes; their dynamic
        limits carry per-interval peaks (`interval_peaks`): located on the exact dynamics
        (``exact``) or the samples' coverage bound (``screen``).
        """
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        if self._last is not None and np.array_equal(self._last[0], X):
            return self._last[1]  # the polish asks for one point's values, then its Jacobian
        key = self._cold_key(X)
        shared = None if key is None else self.problem.judgements.get(key)
        motion = shared if isinstance(shared, SampledMotion) else None
        if motion is None:
            motion = self._motion(X)
            if self.resolution == "exact" and self.search == "near":
                motion = replace(motion, near_only=True)
            if key is not None:
                self.problem.judgements.put(key, motion)
        elif motion.peaks is not None and self.resolution == "exact" and self.dynamic:
            self._learn(X, motion)  # what `_exact` would have kept
        if X.shape[0] == 1:
            self._last = (X.copy(), motion)
        return motion

    def _cold_key(self, X: FloatArray) -> _JudgementKey | None:
        """The key of ``X``'s motion in `Problem.judgements`, when it is a single trajectory
        this set judges from a cold start (no warm peaks, not around a point); else None.

        Such a motion is a function of the problem, the rule, the sampler's configuration
        (a fitness may give a set a sampler of its own) and the knots alone (the same
        deterministic computation, the same to the last bit each time), so every `LimitSet`
        of the problem may read it: one judged by another reads as its own.
        """
        if X.shape[0] != 1 or self._around or (self._warm is not None and self._warm.count):
            return None
        # the search changes an exact judgement only (the others read the samples)
        search = self.search if self.resolution == "exact" else "every"
        sampler = self.sampler
        return (
            self.resolution,
            search,
            sampler.dynamics,
            sampler.attitude,
            sampler.attitude_error,
            X.tobytes(),
        )

    def _motion(self, X: FloatArray) -> SampledMotion:
        if self._around:
            return self._frozen(X)
        if self.resolution == "exact" and self.dynamic:
            return self._exact(X)
        motion = self._sampled(X)
        if self.resolution == "screen":
            return replace(motion, peaks=screen_bounds(self.active, motion, self.problem.spline))
        return motion

    def _sampled(self, X: FloatArray) -> SampledMotion:
        """The sampler's motion of ``X`` (P, D). A single trajectory's `MotionSampler.raw`
        motion is shared by every set of the problem (`Problem.judgements`): the certificate
        and the report search one answer's peaks differently, on the same samples and
        dynamics, and `MotionSampler.adopt` gives each the bits its own sampler would."""
        if X.shape[0] != 1:
            return self.sampler(X)
        key = ("raw", self.sampler.dynamics, self.sampler.attitude, X.tobytes())
        raw = self.problem.judgements.get(key)
        if not isinstance(raw, SampledMotion):
            raw = self.sampler.raw(X)
            self.problem.judgements.put(key, raw)
        return self.sampler.adopt(raw)

    def _frozen(self, X: FloatArray) -> SampledMotion:
        """Motions of points around ``X[0]`` for finite differences: the peaks located for
        ``X[0]`` are read at the same times for every row (`frozen_peaks`), and every row's
        attitude carries ``X[0]``'s integration error estimate (its value keeps the estimate;
        in the differences a shared offset cancels, and the estimate's own derivative, ~1e-6
        of the attitude's, is left out)."""
        centre = X[:1]
        spline = self.problem.spline
        recent = self._recent.get(centre.tobytes())
        if recent is None:
            judged = self._exact(centre)
            assert judged.peaks is not None
            reference, error = judged.peaks, _first_error(judged)
        else:  # judged just before (the SLP's accepted step): start the next ones from it
            reference, error = recent
            self._warm = WarmStart.of(reference, spline)
        entries = frozen_entries(self.dynamic, reference, spline)
        query = frozen_points(self.dynamic, reference, X.shape[0], spline, entries)
        # the centre's attitude error was estimated when it was judged: every row reads it
        motion, points = self.sampler.with_points(
            X, query if query[0].size else None, first_error=True, error=error
        )
        peaks = frozen_peaks(self.dynamic, reference, motion, spline, points, entries)
        return replace(motion, peaks=peaks)

    def _exact(self, X: FloatArray) -> SampledMotion:
        """An ``exact`` motion with dynamic limits. A few trajectories (the polish's candidates)
        start from the peaks located for the last single one (`WarmStart`: clusters around
        them go with the grid call), which are usually where theirs are."""
        spline = self.problem.spline
        warm = self._warm if X.shape[0] <= _WARM_POPULATION else None
        if warm is not None and warm.count:
            motion, points = self.sampler.with_points(X, warm.query(spline, X.shape[0]))
            warm = replace(warm, points=points)
        else:
            motion, warm = self._sampled(X), None

        def evaluate(
            population: IntArray, segment: IntArray, sample: IntArray, t: FloatArray
        ) -> PointMotion:
            return self.sampler.at_points(motion, population, segment, sample, t)

        peaks = interval_peaks(self.dynamic, motion, spline, evaluate, warm, self.search)
        judged = replace(motion, peaks=peaks)
        self._learn(X, judged)
        return judged

    def _learn(self, X: FloatArray, motion: SampledMotion) -> None:
        """Keep the peaks just located for ``X`` (in ``motion``): the next single trajectory
        starts from those of the last one (`WarmStart`), and `linearise` reads those of a
        recent one, with its attitude error estimate."""
        assert motion.peaks is not None
        if X.shape[0] == 1:
            self._warm = WarmStart.of(motion.peaks, self.problem.spline)
        if X.shape[0] <= _WARM_POPULATION:
            self._remember(X, motion)

    def _remember(self, X: FloatArray, motion: SampledMotion) -> None:
        """Keep the peaks and attitude error of each of a few trajectories, by their knots'
        bytes, for `linearise` at one of them (the polish linearises at the candidate it
        accepted)."""
        assert motion.peaks is not None
        error = motion.base_attitude_error
        for row in range(X.shape[0]):
            peaks = {
                kind: IntervalPeaks(
                    found.excess[row : row + 1],
                    found.time[row : row + 1],
                    found.located[row : row + 1],
                    found.bound[row : row + 1],
                )
                for kind, found in motion.peaks.items()
            }
            self._recent[X[row].tobytes()] = (peaks, None if error is None else error[row])
        while len(self._recent) > _RECENT:
            del self._recent[next(iter(self._recent))]

    def exact_violations(self, motion: SampledMotion, rows: IntArray) -> FloatArray:
        """Normalised violations, (R, K), of trajectories ``rows`` (R,) of a motion of this
        set (any resolution), judged by the ``exact`` rule on the motion's own samples:
        exact extremes for the affine limits, located peaks near the limits for the dynamic
        ones (one more batched dynamics call, at the searched points only)."""
        spline = self.problem.spline
        orders = tuple(limit.order for limit in self.affine if limit.order is not None)
        part = replace(
            motion.rows(rows), exact_spline=spline, extreme_orders=orders, near_only=True
        )
        if self.dynamic:

            def evaluate(
                population: IntArray, segment: IntArray, sample: IntArray, t: FloatArray
            ) -> PointMotion:
                return self.sampler.at_points(part, population, segment, sample, t)

            part = replace(
                part, peaks=interval_peaks(self.dynamic, part, spline, evaluate, None, "near")
            )
        return self.violations(part)

    def grid_violations(self, motion: SampledMotion) -> FloatArray:
        """Normalised violations at the grid samples only, shape (P, K), >= 0: a necessary
        condition of feasibility at every instant (what ``grid`` resolution judges)."""
        grid = replace(motion, exact_spline=None, peaks=None)
        return self.violations(grid)

    @property
    def needs_dynamics(self) -> bool:
        """Whether a set limit depends on torques or the base's motion."""
        return bool(self.dynamic)

    def margins(self, motion: SampledMotion) -> FloatArray:
        """Worst margin of each kind in its own unit, shape (P, K); inf when unset."""
        return np.stack([limit.margin(motion) for limit in self.limits], axis=1)

    def violations(self, motion: SampledMotion) -> FloatArray:
        """Normalised violation of each kind, shape (P, K), >= 0 (0 = met)."""
        return np.stack([limit.violation(motion) for limit in self.limits], axis=1)

    def feasible(self, motion: SampledMotion) -> NDArray[np.bool_]:
        """Whether each motion meets every limit within `FEASIBILITY_TOLERANCE`, shape (P,)."""
        return np.asarray(self.violations(motion).max(axis=1) <= FEASIBILITY_TOLERANCE)

    def constraints(
        self, motion: SampledMotion, limits: tuple[Limit, ...] | None = None
    ) -> FloatArray:
        """Normalised constraints ``g <= 0`` of ``limits`` (default: the dynamic ones), (P, C).

        Columns: each limit's `Limit.normalised`, concatenated in the order given.
        """
        chosen = self.dynamic if limits is None else limits
        parts = [limit.normalised(motion) for limit in chosen]
        if not parts:
            return np.zeros((motion.population, 0))
        return np.concatenate(parts, axis=1)

    def repeated(self, motion: SampledMotion) -> NDArray[np.bool_]:
        """Which columns of `constraints` (the dynamic limits) restate another, (P, C).

        An interval whose maximum is at its first sample shares that instant with the
        interval before it (in the same segment, or the previous segment's last interval at a
        knot, where the motion is continuous), whose maximum is at least as high: its
        column says nothing the other does not. Only the motions that carry interval peaks
        have any; the first interval of a trajectory never does.
        """
        parts = []
        spline = self.problem.spline
        grid = spline.normalised_grid
        starts = (
            spline.knot_times[:-1, None] + spline.durations[:, None] * grid[None, :-1]
        ).ravel()
        widths = (spline.durations[:, None] * np.diff(grid)[None, :]).ravel()  # (I,)
        for limit in self.dynamic:
            columns = limit.normalised(motion).shape[1]
            peaks = motion.peaks.get(limit.kind) if motion.peaks is not None else None
            if peaks is None or peaks.time.shape[1] != starts.size:
                parts.append(np.zeros((motion.population, columns), dtype=bool))
                continue
            at_start = np.abs(peaks.time - starts[None, :, None]) <= 1e-9 * widths[None, :, None]
            at_start[:, 0] = False
            parts.append(at_start.reshape(motion.population, -1))
        if not parts:
            return np.zeros((motion.population, 0), dtype=bool)
        return np.concatenate(parts, axis=1)

    def linearise(
        self, x: FloatArray, step: float, limits: tuple[Limit, ...] | None = None
    ) -> Linearisation:
        """Central-difference linearisation of `constraints` at ``x`` (shape (D,)).

        The ``2 D + 1`` points ``x``, ``x +- step e_d`` go through ONE vectorised motion call.
        At ``exact`` resolution the dynamic limits' peaks are located at ``x`` and read at
        those times for every point (`frozen_peaks`: the envelope theorem makes that the
        derivative of the peak), one more batched call instead of a search per point.
        """
        D = x.size
        perturb = np.concatenate([np.zeros((1, D)), step * np.eye(D), -step * np.eye(D)])
        X = x + perturb
        self._around = self.resolution == "exact" and bool(self.dynamic)
        try:
            motion = self.motion(X)  # X[0] is x: its peaks are located, the others read there
        finally:
            self._around = False
        g = self.constraints(motion, limits)  # (2D+1, C)
        plus, minus = g[1 : D + 1], g[D + 1 :]
        return Linearisation(
            values=g[0],
            jacobian=((plus - minus) / (2.0 * step)).T,
            curvature=np.abs(plus + minus - 2.0 * g[0]).T / step**2,
        )

    def affine_rows(self, kinds: tuple[str, ...] | None = None) -> tuple[FloatArray, FloatArray]:
        """Rows ``A x <= b`` of the affine limits (those of ``kinds`` only, if given).

        Shapes (R, D) and (R,), in each limit's unit, in `LIMIT_KINDS` order.
        """
        chosen = [lim for lim in self.affine if kinds is None or lim.kind in kinds]
        spline = self.problem.spline
        rows = [limit.affine_rows(spline) for limit in chosen]
        if not rows:
            return np.zeros((0, spline.dimension)), np.zeros(0)
        return np.concatenate([A for A, _ in rows]), np.concatenate([b for _, b in rows])
