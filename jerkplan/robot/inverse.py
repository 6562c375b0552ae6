"""Free-floating inverse kinematics: final joint positions that bring the end effector to a
target when the joints move along the straight line from the start.

On a free-floating base the end pose depends on the joint path, not only on its end: the base
turns as the arm moves (zero angular momentum is not integrable). Along the straight joint
path ``q(s) = q0 + s (qf - q0)``, s in [0, 1], the base's rotation is a function of ``qf``
alone (a zero-momentum motion's rotation does not depend on its timing), so the end pose is
a function ``F(qf)`` and the goal is ``F(qf) = target``. It is solved by damped least squares
(Levenberg-Marquardt): the base rotation along each path is integrated with the fourth-order
scheme of the limits (`jerkplan.robot.attitude`), the Jacobian of ``F`` taken by central
differences (the generalised Jacobian's exact counterpart for the whole path: moving ``qf``
moves every point of it), every candidate path of every start one batched dynamics call.
Several starts (the start configuration, then spread, seeded points of the box) are solved at
once; the reached one closest to the start wins.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.robot.attitude import attitude_rotations
from jerkplan.robot.batch import free_floating_dynamics
from jerkplan.robot.end_pose import PoseTarget, arm_poses, end_pose, target_errors
from jerkplan.robot.model import Robot

Array = NDArray[np.float64]

PATH_SAMPLES = 129
"""Samples of s in [0, 1] along a straight path (fourth-order integration: ~1e-10 rad)."""

SPREAD_STARTS = 5
"""Starts besides the start configuration, seeded uniform in the box."""

_ITERATIONS = 60
_STEP = 1e-6
"""rad, central-difference step of the Jacobian."""


@dataclass(frozen=True)
class InverseResult:
    """The IK's answer.

    Attributes:
        q: shape (n,), rad, final joint positions.
        errors: (m, rad), distance and rotation angle from the target along the straight path.
        reached: both within the target's tolerances.
    """

    q: Array
    errors: tuple[float, float]
    reached: bool


def straight_path_rotations(robot: Robot, q_start: Array, q_end: Array) -> Array:
    """Base rotation at the end of the straight joint paths from ``q_start`` (n,) to each of
    ``q_end`` (B, n), shape (B, 3, 3) (identity for a fixed base)."""
    q_end = np.atleast_2d(q_end)
    B = q_end.shape[0]
    if robot.base == "fixed":
        return np.broadcast_to(np.eye(3), (B, 3, 3)).copy()
    s = np.linspace(0.0, 1.0, PATH_SAMPLES)
    rate = q_end - q_start[None, :]  # (B, n): dq/ds
    q = q_start[None, None, :] + s[None, :, None] * rate[:, None, :]
    qd = np.broadcast_to(rate[:, None, :], q.shape)
    dyn = free_floating_dynamics(robot, q, qd, np.zeros_like(q))
    rotations = attitude_rotations(s, dyn.base_twist[..., 3:], dyn.base_accel[..., 3:])
    return np.asarray(rotations[:, -1])


def _rotation_log(R: Array) -> Array:
    """Rotation vectors (B, 3) of rotations R (B, 3, 3) (angles below pi)."""
    skew = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], 1)
    sine = 0.5 * np.linalg.norm(skew, axis=1)
    cosine = 0.5 * (np.trace(R, axis1=1, axis2=2) - 1.0)
    angle = np.arctan2(sine, cosine)
    factor = np.where(sine > 1e-12, angle / np.maximum(2.0 * sine, 1e-300), 0.5)
    return np.asarray(factor[:, None] * skew)


def _base_rotations(robot: Robot, q_start: Array, q_end: Array, correction: Array | None) -> Array:
    """The base rotations (B, 3, 3) of the model: the straight paths' to ``q_end`` (B, n),
    turned by ``correction`` (3, 3) when given."""
    rotations = straight_path_rotations(robot, q_start, q_end)
    return rotations if correction is None else correction[None] @ rotations


def _residuals(
    robot: Robot, target: PoseTarget, q_start: Array, q_end: Array, correction: Array | None
) -> Array:
    """Target minus reached, (B, r): the compared position axes, then (with an orientation)
    the rotation vector from reached to target, target frame axes."""
    if target.frame == "spacecraft":
        arm = arm_poses(robot, q_end)
        position, rotation = arm.ee_position, arm.ee_rotation
    else:
        pose = end_pose(robot, q_start, q_end, _base_rotations(robot, q_start, q_end, correction))
        position, rotation = pose.position, pose.rotation
    parts = [target.position[target.axes][None, :] - position[:, target.axes]]
    if target.rotation is not None:
        turn = _rotation_log(target.rotation[None] @ np.swapaxes(rotation, 1, 2))
        parts.append(turn[:, 2:] if target.axes.size == 2 else turn)
    return np.concatenate(parts, axis=1)


def solve_inverse(
    robot: Robot,
    target: PoseTarget,
    q_start: Array,
    lower: Array,
    upper: Array,
    seed: int = 0,
    *,
    correction: Array | None = None,
    initial: Array | None = None,
) -> InverseResult:
    """Final joint positions in the box [``lower``, ``upper``] (each (n,), finite) whose
    straight path from ``q_start`` (n,) reaches ``target`` (module docstring).

    ``correction`` (3, 3) models a path that is not straight: its base rotation is taken as
    ``correction`` times the straight path's (`jerkplan.planning.reach` fits it to a motion).
    ``initial`` (n,): the only start, instead of ``q_start`` and the spread ones.

    Returns the reached solution closest to ``q_start`` (2-norm), or, when no start
    reaches the target, the one with the smallest normalised error.
    """
    q_start = np.asarray(q_start, dtype=np.float64)
    n = q_start.size
    rng = np.random.default_rng(seed)
    X = (
        np.concatenate(
            [np.clip(q_start, lower, upper)[None], rng.uniform(lower, upper, (SPREAD_STARTS, n))]
        )
        if initial is None
        else np.clip(np.asarray(initial, dtype=np.float64), lower, upper)[None]
    )
    K = X.shape[0]
    damping = np.full(K, 1e-2)
    eye = np.eye(n)
    probes = np.concatenate([np.zeros((1, n)), _STEP * eye, -_STEP * eye])  # (2n+1, n)
    for _ in range(_ITERATIONS):
        candidates = (X[:, None, :] + probes[None]).reshape(-1, n)
        r = _residuals(robot, target, q_start, candidates, correction).reshape(K, 2 * n + 1, -1)
        value = r[:, 0]  # (K, r)
        J = -np.swapaxes(r[:, 1 : n + 1] - r[:, n + 1 :], 1, 2) / (2.0 * _STEP)  # (K, r, n)
        # Levenberg-Marquardt step, accepted where it lowers the residual
        JT = np.swapaxes(J, 1, 2)
        system = JT @ J + (damping[:, None, None] ** 2) * eye
        step = np.linalg.solve(system, (JT @ value[..., None]))[..., 0]
        trial = np.clip(X + step, lower, upper)
        after = _residuals(robot, target, q_start, trial, correction)
        better = np.linalg.norm(after, axis=1) < np.linalg.norm(value, axis=1)
        X = np.where(better[:, None], trial, X)
        damping = np.where(better, np.maximum(damping / 3.0, 1e-6), damping * 4.0)
        if np.linalg.norm(np.where(better[:, None], after, value), axis=1).max() < 1e-12:
            break
    rotations = (
        np.broadcast_to(np.eye(3), (K, 3, 3))
        if target.frame == "spacecraft"
        else _base_rotations(robot, q_start, X, correction)
    )
    errors = target_errors(robot, target, q_start, X, rotations)  # (K, 2)
    tolerance = np.array([target.position_tolerance, target.orientation_tolerance])
    normalised = (errors / tolerance).max(axis=1)
    reached = normalised <= 1.0
    distance = np.linalg.norm(X - q_start, axis=1)
    best = (
        int(np.argmin(np.where(reached, distance, np.inf)))
        if reached.any()
        else int(np.argmin(normalised))
    )
    return InverseResult(
        q=X[best].copy(),
        errors=(float(errors[best, 0]), float(errors[best, 1])),
        reached=bool(reached[best]),
    )
