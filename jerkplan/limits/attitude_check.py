"""The base attitude of one trajectory by error-controlled integration, for the report.

The base's rotation obeys ``R' = R [w(t)]x`` with the body angular velocity ``w`` a known
function of time (the zero-momentum base twist of the spline's state), so the integration
can evaluate ``w`` at many times at once. `attitude_maximum` integrates with the
fourth-order Hermite-Magnus step of `jerkplan.robot.attitude` on the sample grid, then halves
every step, one batched dynamics call per level, until Richardson's estimate of the finer
level's error, ``max |angle_h - angle_{h/2}| / 15`` over the common times, is below
`ATTITUDE_TOLERANCE` (or `MAX_LEVELS` halvings). The maximum of the angle is taken on the
finest level: its largest sample plus the coverage term ``M2 g^2 / 8`` of the gaps beside it
(``M2`` from the second difference there), an upper estimate; the error estimate returned is
Richardson's estimate plus that term.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.attitude import attitude_angles
from jerkplan.robot.batch import free_floating_dynamics

ATTITUDE_TOLERANCE = 1e-10
"""Target of Richardson's error estimate of the attitude angle, rad."""

MAX_LEVELS = 6
"""Halvings of the sample grid's step at most (64 times finer)."""


@dataclass(frozen=True)
class AttitudeMaximum:
    """The largest base rotation angle from the start over the motion.

    Attributes:
        value: rad.
        time: s, where it occurs.
        error_estimate: rad, bound on the error of ``value`` (module docstring).
        steps: samples per segment of the finest level used.
    """

    value: float
    time: float
    error_estimate: float
    steps: int


def _angles(problem: Problem, x: FloatArray, per_segment: int) -> tuple[FloatArray, FloatArray]:
    spline = replace(problem.spline, samples_per_segment=per_segment)
    samples = spline.samples(np.asarray(x)[None, :])[0]  # (4, S, N, n)
    dynamics = free_floating_dynamics(problem.robot, samples[0], samples[1], samples[2])
    times = spline.sample_times.ravel()
    twist = dynamics.base_twist.reshape(-1, 6)
    accel = dynamics.base_accel.reshape(-1, 6)
    return times, attitude_angles(times, twist[:, 3:], accel[:, 3:])


def attitude_maximum(problem: Problem, x: FloatArray) -> AttitudeMaximum:
    """The base attitude's maximum over the motion of ``x`` (shape (D,)), error-controlled."""
    per_segment = problem.spline.samples_per_segment
    times, angles = _angles(problem, x, per_segment)
    richardson = np.inf
    for _ in range(MAX_LEVELS):
        finer = 2 * per_segment - 1
        fine_times, fine_angles = _angles(problem, x, finer)
        S = problem.spline.n_segments
        common = fine_angles.reshape(S, finer)[:, ::2].ravel()
        richardson = float(np.abs(common - angles).max() / 15.0)
        per_segment, times, angles = finer, fine_times, fine_angles
        if richardson <= ATTITUDE_TOLERANCE:
            break
    best = int(np.argmax(angles))
    value, time = float(angles[best]), float(times[best])
    correction = 0.0
    if 0 < best < angles.size - 1:
        ta, tb, tc = times[best - 1 : best + 2]
        fa, fb, fc = angles[best - 1 : best + 2]
        if tc > tb > ta:
            # a gap of one step around the largest sample: M2 g^2 / 8 from its curvature
            curvature = abs((fc - fb) / (tc - tb) - (fb - fa) / (tb - ta)) / (0.5 * (tc - ta))
            correction = curvature * max(tb - ta, tc - tb) ** 2 / 8.0
    return AttitudeMaximum(
        value=value + correction,
        time=time,
        error_estimate=richardson + correction,
        steps=per_segment,
    )
