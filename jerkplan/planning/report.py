"""Everything the outputs say about one trajectory: samples, dynamics, margins, extremes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jerkplan.planning.limits import (
    FEASIBILITY_TOLERANCE,
    LIMIT_KINDS,
    LIMIT_UNITS,
    LimitChecker,
)
from jerkplan.problem.model import FloatArray, JointBounds, Problem
from jerkplan.robot.report import MotionReport, motion_report
from jerkplan.trajectory.baseline import baseline_knots
from jerkplan.trajectory.extremes import Extremes, trajectory_extremes
from jerkplan.trajectory.objectives import objective_values


@dataclass(frozen=True)
class LimitReport:
    """One limit kind of one trajectory.

    Attributes:
        kind: one of `LIMIT_KINDS`.
        worst_margin: limit minus the worst sampled value, in ``unit``; negative = violated.
        violation: normalised violation (0 = met).
    """

    kind: str
    worst_margin: float
    violation: float
    unit: str

    @property
    def violated(self) -> bool:
        return self.violation > FEASIBILITY_TOLERANCE


@dataclass(frozen=True)
class TrajectoryReport:
    """One trajectory, judged.

    Attributes:
        x: decision vector, shape (D,).
        objective: its exact objective.
        times: shape (N,), N = (m+1) * Ns sample times, knots twice.
        segments: shape (N,), segment index of each sample.
        kinematics: shape (4, N, n): q, qd, qdd, jerk.
        motion: Pinocchio quantities along the samples.
        limits: the limit kinds that are set, in `LIMIT_KINDS` order.
        extremes: exact per-segment extremes of q, qd, qdd.
        baseline_x, baseline_objective, baseline_jerk: the non-optimised reference,
            its objective and its jerk samples, shape (N, n).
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


def _is_set(problem: Problem, kind: str) -> bool:
    value = getattr(problem.limits, kind)
    if isinstance(value, JointBounds):
        return value.is_set
    return bool(np.isfinite(value))


def build_report(problem: Problem, x: FloatArray) -> TrajectoryReport:
    """Judge decision vector ``x`` (shape (D,)) against every limit of ``problem``."""
    spline = problem.spline
    x = np.asarray(x, dtype=np.float64)
    checker = LimitChecker(problem)
    baseline = baseline_knots(spline)
    motion = checker.motion(x[None, :])  # dynamics for x only: the baseline needs its jerk
    margins = checker.margins(motion)[0]
    violations = checker.violations(motion)[0]
    objectives = objective_values(spline, np.stack([x, baseline]), problem.objective)
    n = spline.n_joints
    kinematics = motion.samples[0].reshape(4, -1, n)
    baseline_jerk = spline.samples(baseline[None, :])[0, 3].reshape(-1, n)
    times = spline.sample_times.ravel()
    segments = np.repeat(np.arange(spline.n_segments), spline.samples_per_segment)
    limits = tuple(
        LimitReport(
            kind=kind,
            worst_margin=float(margins[k]),
            violation=float(violations[k]),
            unit=LIMIT_UNITS[kind],
        )
        for k, kind in enumerate(LIMIT_KINDS)
        if _is_set(problem, kind)
    )
    return TrajectoryReport(
        x=x,
        objective=float(objectives[0]),
        times=times,
        segments=segments.astype(np.float64),
        kinematics=kinematics,
        motion=motion_report(problem.robot, times, kinematics[0], kinematics[1], kinematics[2]),
        limits=limits,
        extremes=trajectory_extremes(spline, x),
        baseline_x=baseline,
        baseline_objective=float(objectives[1]),
        baseline_jerk=baseline_jerk,
    )
