"""The motion of P candidate trajectories on the problem's sample grid, with their dynamics."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.limits.intervals import IntervalPeaks
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.attitude import attitude_rotations
from jerkplan.robot.batch import DynamicsWorkspace, free_floating_dynamics
from jerkplan.robot.vec3 import exp_so3, rotation_angle
from jerkplan.trajectory.extremes import SegmentExtremes, segment_extremes
from jerkplan.trajectory.spline import derivative_basis


@dataclass(frozen=True)
class SampledMotion:
    """Everything a limit reads, on the grid, for P trajectories.

    Attributes:
        x: decision vectors, shape (P, D).
        samples: shape (P, 4, S, Ns, n): q, qd, qdd, jerk (rad, rad/s, rad/s^2, rad/s^3).
        tau: shape (P, S, Ns, n), N m, or None when no limit needs dynamics.
        base_force, base_moment: shape (P, S, Ns), norms in N and N m, or None.
        base_attitude: shape (P, S, Ns), rad, angle of the base rotation from its start, or
            None when no attitude limit is set.
        extremes: exact per-segment extremes of q, qd, qdd and jerk, or None (a motion judged
            at the grid samples only).
        peaks: per dynamic limit kind, its continuous-time maxima per sample interval, or
            None (set by `jerkplan.limits.LimitSet.motion`).
        base_rotation: shape (P, S, Ns, 3, 3), the base rotation from its start at every
            sample, or None (no attitude limit); the start of each interval's dense attitude.
        base_spin: shape (P, S, Ns, 2, 3), the base's angular velocity (rad/s, base frame)
            and its derivative at every sample, or None.
    """

    x: FloatArray
    samples: FloatArray
    tau: FloatArray | None = None
    base_force: FloatArray | None = None
    base_moment: FloatArray | None = None
    base_attitude: FloatArray | None = None
    extremes: SegmentExtremes | None = None
    peaks: Mapping[str, IntervalPeaks] | None = None
    base_rotation: FloatArray | None = None
    base_spin: FloatArray | None = None

    @property
    def population(self) -> int:
        """P."""
        return int(self.samples.shape[0])

    def kinematic(self, order: int) -> FloatArray:
        """Derivative ``order`` (0 = q .. 3 = jerk) at every sample, shape (P, S * Ns, n)."""
        values = self.samples[:, order]
        return values.reshape(values.shape[0], -1, values.shape[-1])


@dataclass(frozen=True)
class PointMotion:
    """The dynamic quantities at B arbitrary instants (`MotionSampler.at_points`).

    Attributes:
        tau: shape (B, n), N m.
        base_force, base_moment: shape (B,), norms, N and N m.
        base_attitude: shape (B,), rad, or None when no attitude limit is set.
    """

    tau: FloatArray
    base_force: FloatArray
    base_moment: FloatArray
    base_attitude: FloatArray | None


def point_values(kind: str, points: PointMotion) -> FloatArray | None:
    """A dynamic limit's quantity at the points, shape (B, channels), or None."""
    if kind == "tau":
        return points.tau
    value = getattr(points, kind)
    return None if value is None else np.asarray(value)[:, None]


def _per_sample(values: FloatArray | None) -> FloatArray | None:
    """(P, S, Ns[, c]) -> (P, S * Ns, c): one channel for a norm."""
    if values is None:
        return None
    population = values.shape[0]
    if values.ndim == 3:
        return values.reshape(population, -1, 1)
    return values.reshape(population, -1, values.shape[-1])


def joint_torque(motion: SampledMotion) -> FloatArray | None:
    """Joint torques, shape (P, S * Ns, n), N m, or None."""
    return _per_sample(motion.tau)


def base_force(motion: SampledMotion) -> FloatArray | None:
    """Norm of the force on the base, shape (P, S * Ns, 1), N, or None."""
    return _per_sample(motion.base_force)


def base_moment(motion: SampledMotion) -> FloatArray | None:
    """Norm of the moment on the base about its centre of mass, shape (P, S * Ns, 1), N m."""
    return _per_sample(motion.base_moment)


def base_attitude(motion: SampledMotion) -> FloatArray | None:
    """Base rotation angle from the start, shape (P, S * Ns, 1), rad, or None."""
    return _per_sample(motion.base_attitude)


class MotionSampler:
    """Samples P trajectories of one problem, with the dynamics its limits need.

    Args:
        problem: the problem.
        dynamics: compute torques and the base's motion (when some limit needs them).
        attitude: also integrate the base attitude (when an attitude limit is set).
        extremes: also compute the exact extremes of the polynomials (`segment_extremes`).

    The sampler owns the work arrays of the batched dynamics (one `DynamicsWorkspace`), so
    one sampler serves one thread.
    """

    def __init__(
        self, problem: Problem, *, dynamics: bool, attitude: bool, extremes: bool = False
    ) -> None:
        self.problem = problem
        self.dynamics = dynamics
        self.attitude = attitude
        self.extremes = extremes
        self._times = problem.spline.sample_times.ravel()  # (S*Ns,)
        self._workspace = DynamicsWorkspace()

    def __call__(self, X: FloatArray) -> SampledMotion:
        """The motion of decision vectors ``X``, shape (P, D)."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        samples = self.problem.spline.samples(X)
        extremes = segment_extremes(self.problem.spline, X) if self.extremes else None
        if not self.dynamics:
            return SampledMotion(x=X, samples=samples, extremes=extremes)
        population = samples.shape[0]
        q, qd, qdd = samples[:, 0], samples[:, 1], samples[:, 2]
        dynamics = free_floating_dynamics(self.problem.robot, q, qd, qdd, workspace=self._workspace)
        attitude = rotation = spin = None
        if self.attitude:
            # the same fourth-order scheme as the CSV, from the dynamics already computed
            twist = dynamics.base_twist.reshape(population, -1, 6)
            accel = dynamics.base_accel.reshape(population, -1, 6)
            rotations = attitude_rotations(self._times, twist[..., 3:], accel[..., 3:])
            attitude = rotation_angle(rotations).reshape(q.shape[:-1])
            rotation = rotations.reshape(*q.shape[:-1], 3, 3)
            spin = np.stack([twist[..., 3:], accel[..., 3:]], axis=-2).reshape(*q.shape[:-1], 2, 3)
        return SampledMotion(
            x=X,
            samples=samples,
            tau=dynamics.tau,
            base_force=np.linalg.norm(dynamics.base_force, axis=-1),
            base_moment=np.linalg.norm(dynamics.base_moment, axis=-1),
            base_attitude=attitude,
            extremes=extremes,
            base_rotation=rotation,
            base_spin=spin,
        )

    def at_points(
        self,
        motion: SampledMotion,
        population: NDArray[np.int64],
        segment: NDArray[np.int64],
        sample: NDArray[np.int64],
        t: FloatArray,
    ) -> PointMotion:
        """The dynamic quantities of trajectories of ``motion`` at arbitrary instants.

        Args:
            motion: the grid motion of the trajectories (from this sampler).
            population, segment: shape (B,), trajectory and segment of each point.
            sample: shape (B,), the grid sample the point follows (its interval's start).
            t: shape (B,), normalised time in the segment, in [0, 1].

        Returns:
            the quantities at the B points, in ONE batched dynamics call. The attitude is the
            dense output of the grid's own fourth-order step (`_steps`) from the
            interval's start sample, so it agrees with the grid at the samples.
        """
        spline = self.problem.spline
        c = spline.coefficients(motion.x)[population, segment]  # (B, n, 6)
        T = spline.durations[segment][:, None]
        state = [
            np.einsum("bk,bjk->bj", derivative_basis(t, order), c) / T**order for order in range(3)
        ]
        dynamics = free_floating_dynamics(self.problem.robot, *state, workspace=self._workspace)
        attitude = None
        if self.attitude and motion.base_rotation is not None and motion.base_spin is not None:
            start = motion.base_rotation[population, segment, sample]  # (B, 3, 3)
            spin = motion.base_spin[population, segment, sample]  # (B, 2, 3)
            dt = (t - spline.normalised_grid[sample]) * spline.durations[segment]
            times = np.stack([np.zeros_like(dt), dt], axis=1)  # per point
            w = np.stack([spin[:, 0], dynamics.base_twist[:, 3:]], axis=1)  # (B, 2, 3)
            wd = np.stack([spin[:, 1], dynamics.base_accel[:, 3:]], axis=1)
            step = _steps(times, w, wd)  # (B, 3, 3)
            attitude = rotation_angle(start @ step)
        return PointMotion(
            tau=dynamics.tau,
            base_force=np.linalg.norm(dynamics.base_force, axis=-1),
            base_moment=np.linalg.norm(dynamics.base_moment, axis=-1),
            base_attitude=attitude,
        )


def _steps(times: FloatArray, w: FloatArray, wd: FloatArray) -> FloatArray:
    """One Hermite-Magnus step per point over its own span (`jerkplan.robot.attitude`).

    Args:
        times: shape (B, 2), start and end of each step, s.
        w, wd: shape (B, 2, 3), body angular velocity and its derivative at both ends.

    Returns:
        shape (B, 3, 3), the rotation over each step.
    """
    dt = (times[:, 1] - times[:, 0])[:, None]
    h2 = dt * dt / 12.0
    w0, w1 = w[:, 0], w[:, 1]
    omega = 0.5 * (w0 + w1) * dt + h2 * (wd[:, 0] - wd[:, 1]) + h2 * np.cross(w0, w1)
    return np.asarray(exp_so3(omega))
