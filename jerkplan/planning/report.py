"""Everything the outputs say about one trajectory: samples, dynamics, margins, extremes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jerkplan.limits import FEASIBILITY_TOLERANCE, JudgementCache, LimitSet, Peaks, Report
from jerkplan.limits.attitude_check import AttitudeMaximum, attitude_maximum
from jerkplan.limits.clearance_report import ClearancePair, clearance_pairs
from jerkplan.limits.motion import SampledMotion
from jerkplan.limits.worst import WorstInstant, worst_instant
from jerkplan.planning.objectives import ObjectivesFitness
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.report import MotionReport, motion_report
from jerkplan.trajectory.baseline import baseline_knots
from jerkplan.trajectory.extremes import Extremes, segment_extremes
from jerkplan.trajectory.objectives import JERK_OBJECTIVES, objective_values
from jerkplan.trajectory.spline import KnotSpline


@dataclass(frozen=True)
class LimitReport:
    """One limit kind of one trajectory.

    Attributes:
        kind: one of `jerkplan.limits.LIMIT_KINDS`.
        worst_margin: limit minus the worst value over time (the continuous-time rule of
            `jerkplan.limits.Report` rule), in ``unit``; negative = violated.
        violation: normalised violation (0 = met).
        unit: the unit.
        worst: where and how the limit comes closest (`jerkplan.limits.worst`), or None.
        attitude: for ``base_attitude``, the error-controlled integration's maximum.
        pairs: for ``clearance``, the closest pair of each category checked.
    """

    kind: str
    worst_margin: float
    violation: float
    unit: str
    worst: WorstInstant | None = None
    attitude: AttitudeMaximum | None = None
    pairs: tuple[ClearancePair, ...] = ()

    @property
    def violated(self) -> bool:
        return self.violation > FEASIBILITY_TOLERANCE


@dataclass(frozen=True)
class TrajectoryReport:
    """One trajectory, judged.

    Attributes:
        x: decision vector, shape (D,).
        objective: its exact objective (`Problem.minimised`), in that objective's unit.
        times: shape (N,), N = (m+1) * Ns sample times, knots twice.
        segments: shape (N,), segment index of each sample.
        kinematics: shape (4, N, n): q, qd, qdd, jerk.
        motion: Pinocchio quantities along the samples.
        limits: the limit kinds that are set, in `jerkplan.limits.LIMIT_KINDS` order.
        extremes: exact per-segment extremes of q, qd, qdd.
        baseline_x, baseline_objective, baseline_jerk: the non-optimised reference,
            its objective (the same kind) and its jerk samples, shape (N, n).
    """

    x: FloatArray
    objective: float
    times: FloatArray
    segments: FloatArray
    kinematics: FloatArray
    motion: MotionReport
    limits: tuple[LimitReport, ...]
    extremes: Extremes
    baseline_x: FloatArray
    baseline_objective: float
    baseline_jerk: FloatArray

    @property
    def feasible(self) -> bool:
        return not any(limit.violated for limit in self.limits)


def minimised_values(problem: Problem, X: FloatArray) -> FloatArray:
    """The exact value of `Problem.minimised` for each of the P rows of ``X`` (P, D), shape
    (P,), in its unit: the jerk objectives from the polynomials, the others from the motion
    with every peak located (`ObjectivesFitness` by the `Peaks` rule; not counted as a
    search's)."""
    kind = problem.minimised
    if kind in JERK_OBJECTIVES:
        return objective_values(problem.spline, X, problem.objective)
    return np.asarray(ObjectivesFitness(problem, (kind,), Peaks())(X).objectives[:, 0])


def build_report(
    problem: Problem, x: FloatArray, cache: JudgementCache | None = None
) -> TrajectoryReport:
    """Judge decision vector ``x`` (shape (D,)) against every limit of ``problem``.

    ``cache``: the run's cold judgements (`JudgementCache`), which may hold ``x``'s already.
    """
    spline = problem.spline
    x = np.asarray(x, dtype=np.float64)
    limit_set = LimitSet(problem, Report())
    baseline = baseline_knots(spline)
    # dynamics for x only: the baseline needs its jerk
    motion = limit_set.motion(x[None, :], limit_set.create_data(cache))
    objectives = minimised_values(problem, np.stack([x, baseline]))
    n = spline.n_joints
    kinematics = motion.samples[0].reshape(4, -1, n)
    baseline_jerk = spline.samples(baseline[None, :])[0, 3].reshape(-1, n)
    times = spline.sample_times.ravel()
    segments = np.repeat(np.arange(spline.n_segments), spline.samples_per_segment)
    reports = []
    for limit in limit_set.active:
        margin = float(limit.margin(motion)[0])
        violation = float(limit.violation(motion)[0])
        attitude = None
        if limit.kind == "base_attitude":
            # the located value rests on the grid's fourth-order integration; the
            # error-controlled one may only make it worse (its maximum is an upper estimate)
            attitude = attitude_maximum(problem, x)
            bound = float(limit.upper[0])
            margin = min(margin, bound - attitude.value)
            violation = max(violation, (attitude.value - bound) / float(limit.scale[0]))
        reports.append(
            LimitReport(
                kind=limit.kind,
                worst_margin=margin,
                violation=max(violation, 0.0),
                unit=limit.unit,
                worst=worst_instant(limit, motion, spline),
                attitude=attitude,
                pairs=clearance_pairs(problem, x) if limit.kind == "clearance" else (),
            )
        )
    limits = tuple(reports)
    return TrajectoryReport(
        x=x,
        objective=float(objectives[0]),
        times=times,
        segments=segments.astype(np.float64),
        kinematics=kinematics,
        motion=motion_report(problem.robot, times, kinematics[0], kinematics[1], kinematics[2]),
        limits=limits,
        extremes=_extremes(spline, motion),
        baseline_x=baseline,
        baseline_objective=float(objectives[1]),
        baseline_jerk=baseline_jerk,
    )


def _extremes(spline: KnotSpline, motion: SampledMotion) -> Extremes:
    """Exact per-segment extremes of q, qd and qdd of the motion's one trajectory: the orders
    its judgement solved for already (those of its affine limits) read from it, the others
    solved here."""
    judged = motion.extremes
    have = set(motion.extreme_orders) if judged is not None else set()
    missing = tuple(order for order in range(3) if order not in have)
    solved = segment_extremes(spline, motion.x[:1], missing) if missing else None
    sources = [solved if order in missing else judged for order in range(3)]
    chosen = [source for source in sources if source is not None]
    assert len(chosen) == 3  # an order is missing exactly when the judgement lacks it
    return Extremes(
        minimum=np.stack([source.minimum[0, order] for order, source in enumerate(chosen)]),
        maximum=np.stack([source.maximum[0, order] for order, source in enumerate(chosen)]),
    )
