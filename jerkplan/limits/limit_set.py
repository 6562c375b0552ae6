"""Every limit of one problem, and the measures the GA, the report, the LP and the polish share.

A `LimitSet` holds a problem's limits (`Limit`, one per kind of `LIMIT_KINDS`), the motion
sampler they need and the rule that judges motions between their samples
(`jerkplan.limits.rules`: `Screen` for the GA, `Certify` for the polish and the certificate,
`Report` for the report, `Peaks` for peak objectives, `Grid` for comparisons). The set is
immutable; what its judgements keep between calls is a `LimitSetData` the caller owns
(`jerkplan.limits.cache`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import partial

import numpy as np
from numpy.typing import NDArray

from jerkplan.limits.cache import JudgementCache, LimitSetData
from jerkplan.limits.clearance import EXACT_TOLERANCE, SCREEN_TOLERANCE, clearance_limit
from jerkplan.limits.contract import Limit, ValueSource
from jerkplan.limits.intervals import IntervalPeaks
from jerkplan.limits.motion import (
    MotionSampler,
    PointMotion,
    SampledMotion,
    base_attitude,
    base_force,
    base_moment,
    end_effector_orientation,
    end_effector_position,
    joint_torque,
    via_orientation,
    via_position,
)
from jerkplan.limits.peaks import (
    IntArray,
    WarmStart,
    frozen_entries,
    frozen_peaks,
    frozen_points,
    interval_peaks,
)
from jerkplan.limits.rules import Certify, Rule
from jerkplan.problem.model import FloatArray, Limits, Problem

LIMIT_KINDS: tuple[str, ...] = (
    "q",
    "v",
    "a",
    "tau",
    "base_force",
    "base_moment",
    "base_attitude",
    "jerk",
    "end_effector_position",
    "end_effector_orientation",
    "via_end_effector_position",
    "via_end_effector_orientation",
    "clearance",
)
"""Order of the limit kinds in every (P, K) margin or violation array."""

FEASIBILITY_TOLERANCE = 1e-9
"""Largest normalised violation counted as met: round-off on a limit the optimum touches."""

_WARM_POPULATION = 8
"""Up to this many trajectories at once start from the last single one's peaks."""

_RECENT = 16
"""Located peaks of this many recent trajectories (of small batches) are kept for `linearise`."""

_JudgementKey = tuple[str, bool, bool, bool, bytes]
"""A cold judgement's key in a `JudgementCache`: the rule's name, the sampler's dynamics,
attitude and attitude error flags, the knots' bytes."""


def _first_error(motion: SampledMotion) -> FloatArray | None:
    """The first trajectory's attitude error estimate, (S, Ns), or None."""
    error = motion.base_attitude_error
    return None if error is None else error[0]


def _kinematic(order: int, motion: SampledMotion) -> FloatArray:
    return motion.kinematic(order)


def problem_limits(limits: Limits) -> tuple[Limit, ...]:
    """One `Limit` per kind of `LIMIT_KINDS`, in that order, set or not."""
    return (
        Limit.of_joints("q", "position", "rad", limits.q, partial(_kinematic, 0), order=0),
        Limit.of_joints("v", "velocity", "rad/s", limits.v, partial(_kinematic, 1), order=1),
        Limit.of_joints("a", "acceleration", "rad/s^2", limits.a, partial(_kinematic, 2), order=2),
        Limit.of_joints("tau", "torque", "N m", limits.tau, joint_torque),
        Limit.of_norm("base_force", "base force", "N", limits.base_force, base_force),
        Limit.of_norm("base_moment", "base moment", "N m", limits.base_moment, base_moment),
        Limit.of_norm("base_attitude", "base attitude", "rad", limits.base_attitude, base_attitude),
        Limit.of_joints("jerk", "jerk", "rad/s^3", limits.jerk, partial(_kinematic, 3), order=3),
        Limit.of_norm(
            "end_effector_position",
            "end-effector position error",
            "m",
            limits.end_effector_position,
            end_effector_position,
            terminal=True,
        ),
        Limit.of_norm(
            "end_effector_orientation",
            "end-effector orientation error",
            "rad",
            limits.end_effector_orientation,
            end_effector_orientation,
            terminal=True,
        ),
        _via_limit(
            "via_end_effector_position",
            "via end-effector position error",
            "m",
            limits.via_position,
            via_position,
        ),
        _via_limit(
            "via_end_effector_orientation",
            "via end-effector orientation error",
            "rad",
            limits.via_orientation,
            via_orientation,
        ),
    )


def _via_limit(
    kind: str, quantity: str, unit: str, tolerances: tuple[float, ...], source: ValueSource
) -> Limit:
    """An upper bound per Cartesian via (one channel each), normalised by itself; unset
    without vias (or where a via has no such tolerance: inf)."""
    upper = np.array(tolerances, dtype=np.float64)
    scale = np.where(np.isfinite(upper), upper, 1.0)
    return Limit(
        kind, quantity, unit, np.full(upper.size, -np.inf), upper, scale, source, terminal=True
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
    """The limits of one problem, judged by one rule, with the motion sampler they need.

    Immutable (the model of a model/data pair): what a judgement keeps for the next one is
    in a `LimitSetData` the caller passes (`create_data`), and the cold judgements a run
    shares between its sets in that data's `JudgementCache`.

    Args:
        problem: the problem.
        rule: how motions are judged between samples (`jerkplan.limits.rules`).
        dynamics, attitude: sample the dynamics (and with them the base attitude) even when
            no limit needs them (an objective that reads them); a sampler that samples more
            than the limits need adds the attitude's error estimate whatever the rule.

    Attributes:
        problem: the problem.
        rule: the rule.
        limits: one `Limit` per kind of `LIMIT_KINDS`, in that order.
        active: the limits that are set.
        dynamic: the set limits whose quantity is not affine in the knots.
        affine: the set limits whose quantity is affine in the knots (the LP's rows).
        sampler: the motion sampler.
    """

    def __init__(
        self,
        problem: Problem,
        rule: Rule,
        *,
        dynamics: bool = False,
        attitude: bool = False,
    ) -> None:
        self.problem = problem
        self.rule = rule
        clearance, self._clearance = clearance_limit(problem)
        self.limits = (*problem_limits(problem.limits), clearance)
        self.active = tuple(limit for limit in self.limits if limit.is_set)
        self.dynamic = tuple(limit for limit in self.active if not limit.affine)
        self.affine = tuple(limit for limit in self.active if limit.affine)
        # the dynamic limits whose peaks the dynamics' search locates (not the clearance's)
        self._searched = tuple(limit for limit in self.dynamic if not limit.own_peaks)
        kinds = {limit.kind for limit in self._searched}
        extremes = tuple(
            limit.order for limit in self.affine if self.rule.exact and limit.order is not None
        )
        # an end-effector goal reads the base's rotation at the end (`MotionSampler._goal`)
        goal = any(limit.terminal for limit in self.dynamic)
        own_dynamics, own_attitude = bool(self._searched), "base_attitude" in kinds or goal
        wanted_attitude = own_attitude or attitude
        more = dynamics and not (own_dynamics and wanted_attitude == own_attitude)
        self.sampler = MotionSampler(
            problem,
            dynamics=own_dynamics or more,
            attitude=wanted_attitude if more else own_attitude,
            extremes=extremes,
            # the verdicts the polish and the GA act on take the grid integration's error
            # into account, so that the report's error-controlled attitude agrees with them;
            # the quantity itself (the report's value, peak objectives) is the grid's
            attitude_error=self.rule.attitude_error or more,
        )
        self._readers = self.rule.readers(self)

    def create_data(self, cache: JudgementCache | None = None) -> LimitSetData:
        """A fresh work state for this set's judgements, sharing ``cache``'s if given."""
        if cache is not None and cache.problem is not self.problem:
            raise ValueError("a JudgementCache serves the sets of its own problem only")
        return LimitSetData(cache)

    def motion(self, X: FloatArray, data: LimitSetData | None = None) -> SampledMotion:
        """The motion of decision vectors ``X`` (P, D), judged by this set's rule.

        ``data``: the work state of earlier judgements (`create_data`); None judges from a
        cold start and keeps nothing. Exact rules' motions carry the exact polynomial
        extremes; their dynamic limits, and the screen's, carry per-interval peaks
        (`interval_peaks`, `screen_bounds`).
        """
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        data = self.create_data() if data is None else data
        if data.last is not None and np.array_equal(data.last[0], X):
            return data.last[1]  # the polish asks for one point's values, then its Jacobian
        key = self._cold_key(X, data)
        motion = None if key is None or data.cache is None else data.cache.get(key)
        if motion is None:
            judged = self._with_clearance(self.rule.judge(self, X, data))
            motion = replace(judged, readers=self._readers)
            if key is not None and data.cache is not None:
                data.cache.put(key, motion)
        elif motion.peaks is not None and self.rule.exact and self._searched:
            self._learn(X, motion, data)  # what `located` would have kept
        if X.shape[0] == 1:
            data.last = (X.copy(), motion)
        return motion

    def _cold_key(self, X: FloatArray, data: LimitSetData) -> _JudgementKey | None:
        """The key of ``X``'s motion in a `JudgementCache`, when it is a single trajectory
        this set judges from a cold start (no warm peaks); else None.

        Such a motion is a function of the problem, the rule, the sampler's configuration
        and the knots alone (the same deterministic computation, the same to the last bit
        each time), so every `LimitSet` of the problem may read it: one judged by another
        reads as its own.
        """
        if X.shape[0] != 1 or (data.warm is not None and data.warm.count):
            return None
        sampler = self.sampler
        return (
            self.rule.name,
            sampler.dynamics,
            sampler.attitude,
            sampler.attitude_error,
            X.tobytes(),
        )

    def sampled(self, X: FloatArray, data: LimitSetData) -> SampledMotion:
        """The sampler's motion of ``X`` (P, D). A single trajectory's `MotionSampler.raw`
        motion is shared through ``data``'s cache by every set of the problem: the
        certificate and the report search one answer's peaks differently, on the same
        samples and dynamics, and `MotionSampler.adopt` gives each the bits its own sampler
        would."""
        if X.shape[0] != 1 or data.cache is None:
            return self.sampler(X, data.workspace)
        key = ("raw", self.sampler.dynamics, self.sampler.attitude, X.tobytes())
        raw = data.cache.get(key)
        if raw is None:
            raw = self.sampler.raw(X, data.workspace)
            data.cache.put(key, raw)
        return self.sampler.adopt(raw)

    def _frozen(self, X: FloatArray, data: LimitSetData) -> SampledMotion:
        """Motions of points around ``X[0]`` for finite differences: the peaks located for
        ``X[0]`` are read at the same times for every row (`frozen_peaks`), and every row's
        attitude carries ``X[0]``'s integration error estimate (its value keeps the estimate;
        in the differences a shared offset cancels, and the estimate's own derivative, ~1e-6
        of the attitude's, is left out)."""
        centre = X[:1]
        spline = self.problem.spline
        if not self._searched:
            return self._frozen_clearance(X, self.sampled(X, data))
        recent = data.recent.get(centre.tobytes())
        if recent is None:
            judged = self.located(centre, data)
            assert judged.peaks is not None
            reference, error = judged.peaks, _first_error(judged)
        else:  # judged just before (the SLP's accepted step): start the next ones from it
            reference, error = recent
            data.warm = WarmStart.of(reference, spline)
        entries = frozen_entries(self._searched, reference, spline)
        query = frozen_points(self._searched, reference, X.shape[0], spline, entries)
        # the centre's attitude error was estimated when it was judged: every row reads it
        motion, points = self.sampler.with_points(
            X,
            query if query[0].size else None,
            first_error=True,
            error=error,
            workspace=data.workspace,
        )
        peaks = frozen_peaks(self._searched, reference, motion, spline, points, entries)
        return self._frozen_clearance(X, replace(motion, peaks=peaks))

    def _with_clearance(self, motion: SampledMotion, rule: Rule | None = None) -> SampledMotion:
        """``motion`` with the clearance limit's interval peaks (`jerkplan.limits.clearance`)
        by ``rule`` (default: the set's), when the limit is set and the rule judges between
        samples."""
        rule = self.rule if rule is None else rule
        if self._clearance is None or not rule.between_samples:
            return motion
        tolerance = EXACT_TOLERANCE if rule.exact else SCREEN_TOLERANCE
        found, _, _ = self._clearance.peaks(motion.x, motion.samples, tolerance, rule.exact)
        return replace(motion, peaks={**(motion.peaks or {}), "clearance": found})

    def _frozen_clearance(self, X: FloatArray, motion: SampledMotion) -> SampledMotion:
        """``motion`` (of ``X``, (R, D)) with the clearance's peaks of every row read at the
        instants and pairs located for row 0 (`ClearanceJudge.frozen`)."""
        if self._clearance is None:
            return motion
        centre = motion.samples[:1]
        peaks, minima, pair = self._clearance.peaks(X[:1], centre, EXACT_TOLERANCE, True)
        frozen = self._clearance.frozen(X, minima, pair, peaks.excess[0])
        return replace(motion, peaks={**(motion.peaks or {}), "clearance": frozen})

    def located(self, X: FloatArray, data: LimitSetData) -> SampledMotion:
        """An exact motion with dynamic limits, their peaks located as the rule searches. A
        few trajectories (the polish's candidates) start from the peaks located for the last
        single one (`WarmStart`: clusters around them go with the grid call), which are
        usually where theirs are."""
        spline = self.problem.spline
        if not self._searched:
            return replace(self.sampled(X, data), peaks={})
        warm = data.warm if X.shape[0] <= _WARM_POPULATION else None
        if warm is not None and warm.count:
            query = warm.query(spline, X.shape[0])
            motion, points = self.sampler.with_points(X, query, workspace=data.workspace)
            warm = replace(warm, points=points)
        else:
            motion, warm = self.sampled(X, data), None

        def evaluate(
            population: IntArray, segment: IntArray, sample: IntArray, t: FloatArray
        ) -> PointMotion:
            return self.sampler.at_points(motion, population, segment, sample, t, data.workspace)

        peaks = interval_peaks(self._searched, motion, spline, evaluate, warm, self.rule.search)
        judged = replace(motion, peaks=peaks)
        self._learn(X, judged, data)
        return judged

    def _learn(self, X: FloatArray, motion: SampledMotion, data: LimitSetData) -> None:
        """Keep the peaks just located for ``X`` (in ``motion``): the next single trajectory
        starts from those of the last one (`WarmStart`), and `linearise` reads those of a
        recent one, with its attitude error estimate."""
        assert motion.peaks is not None
        if X.shape[0] == 1:
            data.warm = WarmStart.of(motion.peaks, self.problem.spline)
        if X.shape[0] <= _WARM_POPULATION:
            self._remember(X, motion, data)

    def _remember(self, X: FloatArray, motion: SampledMotion, data: LimitSetData) -> None:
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
            data.recent[X[row].tobytes()] = (peaks, None if error is None else error[row])
        while len(data.recent) > _RECENT:
            del data.recent[next(iter(data.recent))]

    def exact_violations(
        self, motion: SampledMotion, rows: IntArray, data: LimitSetData | None = None
    ) -> FloatArray:
        """Normalised violations, (R, K), of trajectories ``rows`` (R,) of a motion of this
        set (any rule), judged by the `Certify` rule on the motion's own samples: exact
        extremes for the affine limits, located peaks near the limits for the dynamic ones
        (one more batched dynamics call, at the searched points only, with ``data``'s work
        arrays)."""
        spline = self.problem.spline
        workspace = None if data is None else data.workspace
        orders = tuple(limit.order for limit in self.affine if limit.order is not None)
        certify = Certify()
        part = replace(
            motion.rows(rows),
            exact_spline=spline,
            extreme_orders=orders,
            readers=certify.readers(self),
        )
        if self._searched:

            def evaluate(
                population: IntArray, segment: IntArray, sample: IntArray, t: FloatArray
            ) -> PointMotion:
                return self.sampler.at_points(part, population, segment, sample, t, workspace)

            part = replace(
                part,
                peaks=interval_peaks(self._searched, part, spline, evaluate, None, certify.search),
            )
        return self.violations(self._with_clearance(part, certify))

    def grid_violations(self, motion: SampledMotion) -> FloatArray:
        """Normalised violations at the grid samples only, shape (P, K), >= 0: a necessary
        condition of feasibility at every instant (what the `Grid` rule judges)."""
        return self.violations(replace(motion, readers={}))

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
        self,
        x: FloatArray,
        step: float,
        limits: tuple[Limit, ...] | None = None,
        data: LimitSetData | None = None,
    ) -> Linearisation:
        """Central-difference linearisation of `constraints` at ``x`` (shape (D,)).

        The ``2 D + 1`` points ``x``, ``x +- step e_d`` go through ONE vectorised motion call.
        By an exact rule the dynamic limits' peaks are located at ``x`` and read at those
        times for every point (`frozen_peaks`: the envelope theorem makes that the
        derivative of the peak), one more batched call instead of a search per point.
        """
        D = x.size
        perturb = np.concatenate([np.zeros((1, D)), step * np.eye(D), -step * np.eye(D)])
        X = x + perturb
        data = self.create_data() if data is None else data
        if self.rule.exact and self.dynamic:
            # X[0] is x: its peaks are located, the others read there
            motion = replace(self._frozen(X, data), readers=self._readers)
        else:
            motion = self.motion(X, data)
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
