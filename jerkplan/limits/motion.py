"""The motion of P candidate trajectories on the problem's sample grid, with their dynamics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.attitude import attitude_angles
from jerkplan.robot.batch import DynamicsWorkspace, free_floating_dynamics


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
    """

    x: FloatArray
    samples: FloatArray
    tau: FloatArray | None = None
    base_force: FloatArray | None = None
    base_moment: FloatArray | None = None
    base_attitude: FloatArray | None = None

    @property
    def population(self) -> int:
        """P."""
        return int(self.samples.shape[0])

    def kinematic(self, order: int) -> FloatArray:
        """Derivative ``order`` (0 = q .. 3 = jerk) at every sample, shape (P, S * Ns, n)."""
        values = self.samples[:, order]
        return values.reshape(values.shape[0], -1, values.shape[-1])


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

    The sampler owns the work arrays of the batched dynamics (one `DynamicsWorkspace`), so
    one sampler serves one thread.
    """

    def __init__(self, problem: Problem, *, dynamics: bool, attitude: bool) -> None:
        self.problem = problem
        self.dynamics = dynamics
        self.attitude = attitude
        self._times = problem.spline.sample_times.ravel()  # (S*Ns,)
        self._workspace = DynamicsWorkspace()

    def __call__(self, X: FloatArray) -> SampledMotion:
        """The motion of decision vectors ``X``, shape (P, D)."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        samples = self.problem.spline.samples(X)
        if not self.dynamics:
            return SampledMotion(x=X, samples=samples)
        population = samples.shape[0]
        q, qd, qdd = samples[:, 0], samples[:, 1], samples[:, 2]
        dynamics = free_floating_dynamics(self.problem.robot, q, qd, qdd, workspace=self._workspace)
        attitude = None
        if self.attitude:
            # the same fourth-order scheme as the CSV, from the dynamics already computed
            twist = dynamics.base_twist.reshape(population, -1, 6)
            accel = dynamics.base_accel.reshape(population, -1, 6)
            attitude = attitude_angles(self._times, twist[..., 3:], accel[..., 3:]).reshape(
                q.shape[:-1]
            )
        return SampledMotion(
            x=X,
            samples=samples,
            tau=dynamics.tau,
            base_force=np.linalg.norm(dynamics.base_force, axis=-1),
            base_moment=np.linalg.norm(dynamics.base_moment, axis=-1),
            base_attitude=attitude,
        )
