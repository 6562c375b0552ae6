"""The motion of P candidate trajectories on the problem's sample grid, with their dynamics."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from jerkplan.limits.intervals import IntervalPeaks
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.attitude import attitude_rotations
from jerkplan.robot.batch import BatchDynamics, DynamicsWorkspace, free_floating_dynamics
from jerkplan.robot.end_pose import target_errors
from jerkplan.robot.vec3 import exp_so3, rotation_angle
from jerkplan.trajectory.extremes import SegmentExtremes, sampled_bounds, segment_extremes
from jerkplan.trajectory.spline import KnotSpline, derivative_basis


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
        exact_spline: the spline whose exact extremes the motion offers (`extremes`), or
            None (a motion judged at the grid samples only).
        extreme_orders: the derivative orders `extremes` computes (the others are NaN).
        peaks: per dynamic limit kind, its continuous-time maxima per sample interval, or
            None (set by the rule that judged the motion, `jerkplan.limits.rules`).
        base_rotation: shape (P, S, Ns, 3, 3), the base rotation from its start at every
            sample, or None (no attitude limit); the start of each interval's dense attitude.
        base_spin: shape (P, S, Ns, 2, 3), the base's angular velocity (rad/s, base frame)
            and its derivative at every sample, or None.
        base_attitude_error: shape (P, S, Ns), rad, an estimate of the grid integration's
            error in the attitude, already added to ``base_attitude`` and to the attitude at
            points between samples (`MotionSampler`), or None.
        readers: per limit kind, how its excess over time is read from this motion
            (a `jerkplan.limits.Limit` method bound to the limit, chosen by the rule that
            judged the motion); a limit with none is read at the grid samples.
        end_pose_error: shape (P, 2), the end effector's distance (m) and rotation angle
            (rad) from the problem's end-effector target at the final instant
            (`jerkplan.robot.end_pose.target_errors`, with the base rotation integrated on
            the grid), or None (no such goal, or no attitude sampled).
        via_pose_error: shape (P, V, 2), the same at each of the V Cartesian vias' knots
            (`Problem.via_poses`), or None.
    """

    x: FloatArray
    samples: FloatArray
    tau: FloatArray | None = None
    base_force: FloatArray | None = None
    base_moment: FloatArray | None = None
    base_attitude: FloatArray | None = None
    exact_spline: KnotSpline | None = None
    extreme_orders: tuple[int, ...] = (0, 1, 2, 3)
    peaks: Mapping[str, IntervalPeaks] | None = None
    base_rotation: FloatArray | None = None
    base_spin: FloatArray | None = None
    base_attitude_error: FloatArray | None = None
    readers: Mapping[str, Reader] = field(default_factory=dict)
    end_pose_error: FloatArray | None = None
    via_pose_error: FloatArray | None = None

    @cached_property
    def extremes(self) -> SegmentExtremes | None:
        """Exact per-segment extremes of q, qd, qdd and jerk (computed on first use), or None."""
        if self.exact_spline is None:
            return None
        return segment_extremes(self.exact_spline, self.x, self.extreme_orders)

    def sampled_bounds(self, order: int) -> tuple[FloatArray, FloatArray] | None:
        """Rigorous (low, high) of derivative ``order`` per segment, each (P, S, n), from the
        samples (`jerkplan.trajectory.extremes.sampled_bounds`); None without exact spline."""
        if self.exact_spline is None:
            return None
        return sampled_bounds(self.exact_spline, self.x, self.samples, order)

    @property
    def population(self) -> int:
        """P."""
        return int(self.samples.shape[0])

    def rows(self, index: NDArray[np.int64]) -> SampledMotion:
        """The motion of some of the trajectories, ``index`` (R,) into P; without extremes,
        peaks or readers (the caller judges them by its own rule)."""

        def take(values: FloatArray | None) -> FloatArray | None:
            return None if values is None else values[index]

        return SampledMotion(
            x=self.x[index],
            samples=self.samples[index],
            tau=take(self.tau),
            base_force=take(self.base_force),
            base_moment=take(self.base_moment),
            base_attitude=take(self.base_attitude),
            base_rotation=take(self.base_rotation),
            base_spin=take(self.base_spin),
            base_attitude_error=take(self.base_attitude_error),
            end_pose_error=take(self.end_pose_error),
            via_pose_error=take(self.via_pose_error),
        )

    def kinematic(self, order: int) -> FloatArray:
        """Derivative ``order`` (0 = q .. 3 = jerk) at every sample, shape (P, S * Ns, n)."""
        values = self.samples[:, order]
        return values.reshape(values.shape[0], -1, values.shape[-1])


Reader = Callable[[SampledMotion], FloatArray]
"""Reads one limit's excess over time from a motion (`SampledMotion.readers`)."""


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


PointQuery = tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], FloatArray]
"""Points of trajectories: (population, segment, sample, t), each (B,); see `at_points`."""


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


def end_effector_position(motion: SampledMotion) -> FloatArray | None:
    """Distance from the end-effector target at the final instant, shape (P, 1, 1), m."""
    error = motion.end_pose_error
    return None if error is None else error[:, None, :1]


def end_effector_orientation(motion: SampledMotion) -> FloatArray | None:
    """Rotation angle from the target orientation at the final instant, (P, 1, 1), rad."""
    error = motion.end_pose_error
    return None if error is None else error[:, None, 1:]


def via_position(motion: SampledMotion) -> FloatArray | None:
    """Distance from each Cartesian via's target at its knot, shape (P, 1, V), m."""
    error = motion.via_pose_error
    return None if error is None else error[:, None, :, 0]


def via_orientation(motion: SampledMotion) -> FloatArray | None:
    """Rotation angle from each Cartesian via's orientation at its knot, (P, 1, V), rad."""
    error = motion.via_pose_error
    return None if error is None else error[:, None, :, 1]


class MotionSampler:
    """Samples P trajectories of one problem, with the dynamics its limits need.

    Args:
        problem: the problem.
        dynamics: compute torques and the base's motion (when some limit needs them).
        attitude: also integrate the base attitude (when an attitude limit is set).
        extremes: the derivative orders whose exact extremes motions offer
            (`segment_extremes`); empty for none.
        attitude_error: add the integration's error estimate (`_integration_error`) to the
            attitude, so that it is an upper estimate (False: the grid's own values only).

    The sampler holds no state: the work arrays of the batched dynamics are a
    `DynamicsWorkspace` the caller passes (one per thread; None allocates fresh ones).
    """

    def __init__(
        self,
        problem: Problem,
        *,
        dynamics: bool,
        attitude: bool,
        extremes: tuple[int, ...] = (),
        attitude_error: bool = True,
    ) -> None:
        self.problem = problem
        self.dynamics = dynamics
        self.attitude = attitude
        self.attitude_error = attitude_error
        self.extremes = extremes
        self._times = problem.spline.sample_times.ravel()  # (S*Ns,)

    def __call__(self, X: FloatArray, workspace: DynamicsWorkspace | None = None) -> SampledMotion:
        """The motion of decision vectors ``X``, shape (P, D)."""
        return self.adopt(self.raw(X, workspace))

    def raw(self, X: FloatArray, workspace: DynamicsWorkspace | None = None) -> SampledMotion:
        """The grid motion of ``X`` (P, D) as every sampler of the problem with the same
        ``dynamics`` and ``attitude`` makes it: samples, dynamics and the attitude as
        integrated; no exact extremes, no error estimate (`adopt` adds this sampler's)."""
        return self._grid_and_points(X, None, workspace)[0]

    def adopt(
        self, motion: SampledMotion, *, first_error: bool = False, error: FloatArray | None = None
    ) -> SampledMotion:
        """A `raw` motion (of a sampler of this problem with the same ``dynamics`` and
        ``attitude``) as this sampler makes it: the same bits as `__call__`. It offers this
        sampler's exact extremes, and its attitude carries the integration's error estimate
        when this sampler adds one (`with_attitude_error`)."""
        assert motion.base_attitude_error is None, "adopt a raw motion, without an estimate"
        assert (motion.tau is not None) == self.dynamics, "a motion of another sampler"
        assert (motion.base_attitude is not None) == (self.dynamics and self.attitude)
        spline = self.problem.spline if self.extremes else None
        motion = replace(motion, exact_spline=spline, extreme_orders=self.extremes)
        if self.attitude_error and motion.base_attitude is not None:
            return self.with_attitude_error(motion, first_error=first_error, error=error)
        return motion

    def with_points(
        self,
        X: FloatArray,
        points: PointQuery | None,
        *,
        first_error: bool = False,
        error: FloatArray | None = None,
        workspace: DynamicsWorkspace | None = None,
    ) -> tuple[SampledMotion, PointMotion | None]:
        """The grid motion of ``X`` (P, D) and the dynamics at extra points of it, in ONE
        batched dynamics call (see `at_points` for the points).

        With an attitude error estimate (``attitude_error``), every row carries its own, or
        the first row's (``first_error``), or ``error`` (shape (S, Ns), rad: an estimate
        already made, e.g. the first row's in an earlier call)."""
        raw, everything = self._grid_and_points(X, points, workspace)
        motion = self.adopt(raw, first_error=first_error, error=error)
        if points is None or everything is None:
            return motion, None
        P, _, S, Ns, _ = motion.samples.shape
        return motion, self._point_motion(motion, points, everything, P * S * Ns)

    def _grid_and_points(
        self, X: FloatArray, points: PointQuery | None, workspace: DynamicsWorkspace | None
    ) -> tuple[SampledMotion, BatchDynamics | None]:
        """The `raw` motion of ``X`` (P, D) and the dynamics of the grid then the points, in
        one call (None without dynamics)."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        samples = self.problem.spline.samples(X)
        if not self.dynamics:
            motion = SampledMotion(
                x=X,
                samples=samples,
                end_pose_error=self._goal(X, None),
                via_pose_error=self._vias(X, None),
            )
            return motion, None
        population = samples.shape[0]
        q, qd, qdd = samples[:, 0], samples[:, 1], samples[:, 2]
        n = q.shape[-1]
        states = [part.reshape(-1, n) for part in (q, qd, qdd)]
        if points is not None:
            extra = self._point_states(X, points)
            states = [
                np.concatenate([grid, more]) for grid, more in zip(states, extra, strict=True)
            ]
        everything = free_floating_dynamics(self.problem.robot, *states, workspace=workspace)
        N = q.shape[0] * q.shape[1] * q.shape[2]
        grid_shape = q.shape[:-1]
        tau = everything.tau[:N].reshape(*grid_shape, n)
        twist = everything.base_twist[:N].reshape(population, -1, 6)
        accel = everything.base_accel[:N].reshape(population, -1, 6)
        attitude = rotation = spin = None
        if self.attitude:
            # the same fourth-order scheme as the CSV, from the dynamics already computed
            rotations = attitude_rotations(self._times, twist[..., 3:], accel[..., 3:])
            attitude = rotation_angle(rotations).reshape(grid_shape)
            rotation = rotations.reshape(*grid_shape, 3, 3)
            spin = np.stack([twist[..., 3:], accel[..., 3:]], axis=-2).reshape(*grid_shape, 2, 3)
        motion = SampledMotion(
            x=X,
            samples=samples,
            tau=tau,
            base_force=np.linalg.norm(everything.base_force[:N], axis=-1).reshape(grid_shape),
            base_moment=np.linalg.norm(everything.base_moment[:N], axis=-1).reshape(grid_shape),
            base_attitude=attitude,
            base_rotation=rotation,
            base_spin=spin,
            end_pose_error=self._goal(X, rotation),
            via_pose_error=self._vias(X, rotation),
        )
        return motion, everything

    def _goal(self, X: FloatArray, rotation: FloatArray | None) -> FloatArray | None:
        """The end pose's errors (P, 2) from the target, with the base rotation at the last
        sample of ``rotation`` (P, S, Ns, 3, 3); None without a target, or for an inertial
        one of a moving base without rotations."""
        target, robot = self.problem.goal_pose, self.problem.robot
        if target is None:
            return None
        spline = self.problem.spline
        if target.frame == "spacecraft" or robot.base == "fixed":
            final = np.broadcast_to(np.eye(3), (X.shape[0], 3, 3))
        elif rotation is None:
            return None
        else:
            final = rotation[:, -1, -1]
        return target_errors(robot, target, spline.start.q, spline.goal_positions(X), final)

    def _vias(self, X: FloatArray, rotation: FloatArray | None) -> FloatArray | None:
        """The Cartesian vias' errors (P, V, 2), each with the base rotation at its knot (the
        last sample of the segment ending there, of ``rotation`` (P, S, Ns, 3, 3)); None
        without vias, or for an inertial one of a moving base without rotations."""
        vias, robot = self.problem.via_poses, self.problem.robot
        if not vias:
            return None
        spline = self.problem.spline
        positions = spline.knots(X[0]).shape  # (2, m, n)
        knots = X[:, : spline.knot_dimension].reshape(X.shape[0], *positions)[:, 0]
        errors = []
        for knot, target in vias:
            if target.frame == "spacecraft" or robot.base == "fixed":
                turned = np.broadcast_to(np.eye(3), (X.shape[0], 3, 3))
            elif rotation is None:
                return None
            else:
                turned = rotation[:, knot - 1, -1]
            q = knots[:, knot - 1]
            errors.append(target_errors(robot, target, spline.start.q, q, turned))
        return np.stack(errors, axis=1)

    def with_attitude_error(
        self, motion: SampledMotion, *, first_error: bool = False, error: FloatArray | None = None
    ) -> SampledMotion:
        """``motion`` (its grid attitude as integrated) with the integration's error estimate
        (`_integration_error`) added to its attitude: every row its own, or the first row's
        (``first_error``), or ``error`` (shape (S, Ns), rad: an estimate already made)."""
        attitude, rotation, spin = motion.base_attitude, motion.base_rotation, motion.base_spin
        assert attitude is not None and rotation is not None and spin is not None
        population, grid_shape = motion.population, attitude.shape  # (P, S, Ns)
        N = attitude[0].size
        if error is None:
            rows = slice(0, 1) if first_error else slice(None)
            w = spin[rows].reshape(-1, N, 2, 3)
            error = _integration_error(
                self._times, w[:, :, 0], w[:, :, 1], rotation[rows].reshape(-1, N, 3, 3)
            )
        error = np.broadcast_to(error.reshape(-1, N), (population, N)).reshape(grid_shape)
        return replace(motion, base_attitude=attitude + error, base_attitude_error=error)

    def _point_states(self, X: FloatArray, points: PointQuery) -> list[FloatArray]:
        """q, qd, qdd at the points, each (B, n)."""
        population, segment, _, t = points
        spline = self.problem.spline
        c = spline.coefficients(X)[population, segment]  # (B, n, 6)
        T = spline.durations[segment][:, None]
        return [
            np.einsum("bk,bjk->bj", derivative_basis(t, order), c) / T**order for order in range(3)
        ]

    def _point_motion(
        self, motion: SampledMotion, points: PointQuery, dynamics: BatchDynamics, offset: int
    ) -> PointMotion:
        population, segment, sample, t = points
        spline = self.problem.spline
        twist, accel = dynamics.base_twist[offset:], dynamics.base_accel[offset:]
        attitude = None
        if self.attitude and motion.base_rotation is not None and motion.base_spin is not None:
            start = motion.base_rotation[population, segment, sample]  # (B, 3, 3)
            spin = motion.base_spin[population, segment, sample]  # (B, 2, 3)
            dt = (t - spline.normalised_grid[sample]) * spline.durations[segment]
            times = np.stack([np.zeros_like(dt), dt], axis=1)  # per point
            w = np.stack([spin[:, 0], twist[:, 3:]], axis=1)  # (B, 2, 3)
            wd = np.stack([spin[:, 1], accel[:, 3:]], axis=1)
            attitude = rotation_angle(start @ _steps(times, w, wd))
            if motion.base_attitude_error is not None:  # the estimate at the interval's end
                attitude = attitude + motion.base_attitude_error[population, segment, sample + 1]
        return PointMotion(
            tau=dynamics.tau[offset:],
            base_force=np.linalg.norm(dynamics.base_force[offset:], axis=-1),
            base_moment=np.linalg.norm(dynamics.base_moment[offset:], axis=-1),
            base_attitude=attitude,
        )

    def at_points(
        self,
        motion: SampledMotion,
        population: NDArray[np.int64],
        segment: NDArray[np.int64],
        sample: NDArray[np.int64],
        t: FloatArray,
        workspace: DynamicsWorkspace | None = None,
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
        points = (population, segment, sample, t)
        states = self._point_states(motion.x, points)
        dynamics = free_floating_dynamics(self.problem.robot, *states, workspace=workspace)
        return self._point_motion(motion, points, dynamics, 0)


ATTITUDE_ERROR_SAFETY = 2.0
"""The attitude's integration error is taken as this times its Richardson estimate."""


def _integration_error(
    times: FloatArray, w: FloatArray, wd: FloatArray, rotations: FloatArray
) -> FloatArray:
    """Estimated error (rad) of the grid's attitude at every sample, shape (P, N).

    Richardson against the same fourth-order scheme on every other sample: the angle between
    the two rotations over ``2^4 - 1``, times `ATTITUDE_ERROR_SAFETY`, as a running maximum
    (the error accumulates along the motion); an odd sample takes the next even one's. It
    bounds the angle's error, since an angle moves by at most the rotation between.

    Args:
        times: shape (N,), s; w, wd: shape (P, N, 3), rad/s and rad/s^2;
        rotations: shape (P, N, 3, 3), the grid's `attitude_rotations`.
    """
    coarse = attitude_rotations(times[::2], w[:, ::2], wd[:, ::2])  # (P, M, 3, 3)
    fine = rotations[:, ::2]
    gap = rotation_angle(np.swapaxes(fine, -1, -2) @ coarse)  # (P, M)
    running = np.maximum.accumulate(ATTITUDE_ERROR_SAFETY * gap / 15.0, axis=1)
    N, M = times.size, running.shape[1]
    error = np.empty((running.shape[0], N))
    error[:, ::2] = running
    error[:, 1::2] = running[:, np.minimum(np.arange(1, N // 2 + 1), M - 1)]
    return error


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
