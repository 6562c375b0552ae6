"""The base attitude of one trajectory by error-controlled integration, for the report.

The base's rotation obeys ``R' = R [w(t)]x`` with the body angular velocity ``w`` a known
function of time (the zero-momentum base twist of the spline's state), so the integration
can evaluate ``w`` at many times at once. `attitude_maximum` integrates with the
fourth-order Hermite-Magnus step of `jerkplan.robot.attitude` on the sample grid, then halves
every step, one batched dynamics call per level, until Richardson's estimate of the finer
level's error, ``max |angle_h - angle_{h/2}| / 15`` over the common times, is below
`ATTITUDE_TOLERANCE` (or `MAX_LEVELS` halvings). The maximum of the angle is taken on the
finest level: its largest sample plus the coverage term ``M2 g^2 / 8`` of the gaps beside it
(``M2`` from the second difference there), an upper estimate. That term, of order the grid's
step squared (1e-7 rad at 50 samples per segment of a 10 s motion), would call a binding
maximum over its limit, so the two steps beside the largest sample are integrated again,
`LOCAL_SAMPLES` points from the rotation at the first, and their largest point plus its own
coverage term is taken when it is lower. The error estimate returned is Richardson's estimate
plus the coverage term.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.attitude import attitude_rotations
from jerkplan.robot.batch import free_floating_dynamics
from jerkplan.robot.vec3 import rotation_angle

ATTITUDE_TOLERANCE = 1e-10
"""Target of Richardson's error estimate of the attitude angle, rad."""

MAX_LEVELS = 6
"""Halvings of the sample grid's step at most (64 times finer)."""

LOCAL_SAMPLES = 129
"""Points across the two steps beside the largest sample, integrated again from the sample
before them: 64 times finer, so the coverage term shrinks about 4,000-fold."""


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


def _angles(
    problem: Problem, x: FloatArray, per_segment: int
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Times (N,), rotations (N, 3, 3) and angles (N,) at ``per_segment`` samples."""
    spline = replace(problem.spline, samples_per_segment=per_segment)
    samples = spline.samples(np.asarray(x)[None, :])[0]  # (4, S, N, n)
    dynamics = free_floating_dynamics(problem.robot, samples[0], samples[1], samples[2])
    times = spline.sample_times.ravel()
    twist = dynamics.base_twist.reshape(-1, 6)
    accel = dynamics.base_accel.reshape(-1, 6)
    rotations = attitude_rotations(times, twist[:, 3:], accel[:, 3:])
    return times, rotations, rotation_angle(rotations)


def _coverage(times: FloatArray, angles: FloatArray, best: int) -> float:
    """``M2 g^2 / 8`` for the gaps beside sample ``best`` (``M2`` from the second difference
    there): how far the angle may rise between that sample and its neighbours, rad; 0 at the
    ends and at a knot (its time is sampled twice)."""
    if not 0 < best < angles.size - 1:
        return 0.0
    ta, tb, tc = times[best - 1 : best + 2]
    fa, fb, fc = angles[best - 1 : best + 2]
    if not tc > tb > ta:
        return 0.0
    curvature = abs((fc - fb) / (tc - tb) - (fb - fa) / (tb - ta)) / (0.5 * (tc - ta))
    return float(curvature * max(tb - ta, tc - tb) ** 2 / 8.0)


def _around(
    problem: Problem, x: FloatArray, times: FloatArray, start: FloatArray, best: int
) -> tuple[FloatArray, FloatArray]:
    """Times and angles on `LOCAL_SAMPLES` points from sample ``best - 1`` to ``best + 1``,
    integrated from the rotation ``start`` (3, 3) at ``best - 1``: one dynamics call."""
    local = np.linspace(times[best - 1], times[best + 1], LOCAL_SAMPLES)
    spline = problem.spline
    q, qd, qdd = (spline.evaluate(x, local, order) for order in range(3))
    dynamics = free_floating_dynamics(problem.robot, q, qd, qdd)
    steps = attitude_rotations(local, dynamics.base_twist[:, 3:], dynamics.base_accel[:, 3:])
    return local, rotation_angle(start @ steps)


def attitude_maximum(problem: Problem, x: FloatArray) -> AttitudeMaximum:
    """The base attitude's maximum over the motion of ``x`` (shape (D,)), error-controlled."""
    x = np.asarray(x, dtype=np.float64)
    per_segment = problem.spline.samples_per_segment
    times, rotations, angles = _angles(problem, x, per_segment)
    S = problem.spline.n_segments
    richardson = np.inf
    for _ in range(MAX_LEVELS):
        finer = 2 * per_segment - 1
        fine_times, fine_rotations, fine_angles = _angles(problem, x, finer)
        common = fine_angles.reshape(S, finer)[:, ::2].ravel()
        richardson = float(np.abs(common - angles).max() / 15.0)
        per_segment, times, rotations, angles = finer, fine_times, fine_rotations, fine_angles
        if richardson <= ATTITUDE_TOLERANCE:
            break
    best = int(np.argmax(angles))
    value, time = float(angles[best]), float(times[best])
    coverage = _coverage(times, angles, best)
    if coverage > 0.0:
        local_times, local_angles = _around(problem, x, times, rotations[best - 1], best)
        peak = int(np.argmax(local_angles))
        local_coverage = _coverage(local_times, local_angles, peak)
        if local_angles[peak] + local_coverage < value + coverage:
            value, time = float(local_angles[peak]), float(local_times[peak])
            coverage = local_coverage
    return AttitudeMaximum(
        value=value + coverage,
        time=time,
        error_estimate=richardson + coverage,
        steps=per_segment,
    )
