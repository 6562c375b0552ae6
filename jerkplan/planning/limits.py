"""Limit checks of whole populations on the sample grid: margins and normalised violations.

Every limit is checked at the sample times of the problem's grid (both ends of every segment
included); the GA, the lower bound, the polish and the CSV all use that same grid, so a
feasible result meets every limit at every CSV row. Exact kinematic extremes between samples
are reported beside (`jerkplan.trajectory.extremes`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jerkplan.problem.model import FloatArray, JointBounds, Limits, Problem
from jerkplan.robot.attitude import attitude_angles
from jerkplan.robot.batch import free_floating_dynamics

LIMIT_KINDS: tuple[str, ...] = (
    "q",
    "v",
    "a",
    "tau",
    "base_force",
    "base_moment",
    "base_attitude",
)
"""Order of the limit kinds in every (P, K) margin or violation array."""

FEASIBILITY_TOLERANCE = 1e-9
"""Largest normalised violation counted as met: round-off on a limit the optimum touches."""

LIMIT_UNITS: dict[str, str] = {
    "q": "rad",
    "v": "rad/s",
    "a": "rad/s^2",
    "tau": "N m",
    "base_force": "N",
    "base_moment": "N m",
    "base_attitude": "rad",
}


@dataclass(frozen=True)
class SampledMotion:
    """Everything a limit needs, on the grid, for P trajectories.

    Attributes:
        samples: shape (P, 4, S, Ns, n): q, qd, qdd, jerk.
        tau: shape (P, S, Ns, n), N m, or None when no limit needs dynamics.
        base_force, base_moment: shape (P, S, Ns), norms in N and N m, or None.
        base_attitude: shape (P, S, Ns), rad, or None.
    """

    samples: FloatArray
    tau: FloatArray | None = None
    base_force: FloatArray | None = None
    base_moment: FloatArray | None = None
    base_attitude: FloatArray | None = None


def _joint_margin(values: FloatArray, bounds: JointBounds) -> FloatArray:
    """Worst margin over samples and joints, shape (P,): min of upper - x and x - lower."""
    margin = np.minimum(bounds.upper - values, values - bounds.lower)  # (P, S, Ns, n)
    return np.asarray(margin.reshape(margin.shape[0], -1).min(axis=1))


def joint_scale(bounds: JointBounds) -> FloatArray:
    """Per-joint normalisation: half the interval, or the finite side's magnitude, or 1."""
    half = (bounds.upper - bounds.lower) / 2.0
    side = np.where(np.isfinite(bounds.upper), np.abs(bounds.upper), np.abs(bounds.lower))
    scale = np.where(np.isfinite(half), half, np.where(np.isfinite(side), side, 1.0))
    return np.asarray(np.maximum(scale, 1e-12))


def _joint_violation(values: FloatArray, bounds: JointBounds) -> FloatArray:
    excess = np.maximum(values - bounds.upper, bounds.lower - values) / joint_scale(bounds)
    return np.asarray(np.maximum(excess.reshape(excess.shape[0], -1).max(axis=1), 0.0))


def _norm_margin(values: FloatArray | None, limit: float, population: int) -> FloatArray:
    if values is None or not np.isfinite(limit):
        return np.full(population, np.inf)
    return np.asarray(limit - values.reshape(population, -1).max(axis=1))


class LimitChecker:
    """Samples P trajectories and measures every limit of one problem on its grid."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.limits: Limits = problem.limits
        spline = problem.spline
        self._times = spline.sample_times.ravel()  # (S*Ns,)

    def motion(self, X: FloatArray) -> SampledMotion:
        """Sample decision vectors X, shape (P, D), with dynamics when a limit needs them."""
        spline = self.problem.spline
        samples = spline.samples(X)
        if not self.limits.needs_dynamics:
            return SampledMotion(samples=samples)
        population = samples.shape[0]
        q, qd, qdd = samples[:, 0], samples[:, 1], samples[:, 2]
        dynamics = free_floating_dynamics(self.problem.robot, q, qd, qdd)
        attitude = None
        if np.isfinite(self.limits.base_attitude):
            # the same fourth-order scheme as the CSV, from the dynamics already computed
            twist = dynamics.base_twist.reshape(population, -1, 6)
            accel = dynamics.base_accel.reshape(population, -1, 6)
            attitude = attitude_angles(self._times, twist[..., 3:], accel[..., 3:]).reshape(
                q.shape[:-1]
            )
        return SampledMotion(
            samples=samples,
            tau=dynamics.tau,
            base_force=np.linalg.norm(dynamics.base_force, axis=-1),
            base_moment=np.linalg.norm(dynamics.base_moment, axis=-1),
            base_attitude=attitude,
        )

    def margins(self, motion: SampledMotion) -> FloatArray:
        """Worst margin of each limit kind in its own unit, shape (P, K); inf when unset.

        A negative margin is a violation by that much.
        """
        samples = motion.samples
        population = samples.shape[0]
        limits = self.limits
        columns = [
            _joint_margin(samples[:, 0], limits.q),
            _joint_margin(samples[:, 1], limits.v),
            _joint_margin(samples[:, 2], limits.a),
            (
                _joint_margin(motion.tau, limits.tau)
                if motion.tau is not None
                else np.full(population, np.inf)
            ),
            _norm_margin(motion.base_force, limits.base_force, population),
            _norm_margin(motion.base_moment, limits.base_moment, population),
            _norm_margin(motion.base_attitude, limits.base_attitude, population),
        ]
        return np.stack(columns, axis=1)

    def violations(self, motion: SampledMotion) -> FloatArray:
        """Normalised violation of each limit kind, shape (P, K), >= 0 (0 = met)."""
        samples = motion.samples
        population = samples.shape[0]
        limits = self.limits
        zeros = np.zeros(population)

        def norm_violation(values: FloatArray | None, limit: float) -> FloatArray:
            if values is None or not np.isfinite(limit):
                return zeros
            worst = values.reshape(population, -1).max(axis=1)
            return np.asarray(np.maximum(worst - limit, 0.0) / limit)

        columns = [
            _joint_violation(samples[:, 0], limits.q),
            _joint_violation(samples[:, 1], limits.v),
            _joint_violation(samples[:, 2], limits.a),
            _joint_violation(motion.tau, limits.tau) if motion.tau is not None else zeros,
            norm_violation(motion.base_force, limits.base_force),
            norm_violation(motion.base_moment, limits.base_moment),
            norm_violation(motion.base_attitude, limits.base_attitude),
        ]
        return np.stack(columns, axis=1)
