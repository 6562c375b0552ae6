"""Conversions between jerkplan's joint coordinates and Pinocchio's q and v."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.robot.model import Robot
from jerkplan.robot.spec import BaseKind

Array = NDArray[np.float64]


def pin_configuration(robot: Robot, q: Array, base_pose: pin.SE3 | None = None) -> Array:
    """Pinocchio configuration (nq,) from joint coordinates q (n,) and a base pose.

    ``base_pose`` defaults to identity; for a planar root its x, y and yaw are used, for a
    fixed base it is ignored. Continuous joints become (cos, sin).
    """
    return configuration_of(robot.model, robot.base, robot.idx_q, robot.continuous, q, base_pose)


def configuration_of(
    model: pin.Model,
    base: BaseKind,
    idx_q: NDArray[np.int64],
    continuous: NDArray[np.bool_],
    q: Array,
    base_pose: pin.SE3 | None = None,
) -> Array:
    """``pin_configuration`` from the pieces of a Robot (for use before one exists).

    ``idx_q`` (n,): each arm joint's first index in Pinocchio's q; ``continuous`` (n,): joints
    stored as (cos, sin).
    """
    poses = None if base_pose is None else [base_pose]
    x: Array = configurations_of(model, base, idx_q, continuous, np.asarray(q)[None, :], poses)[0]
    return x


def pin_configurations(
    robot: Robot, q: Array, base_poses: Sequence[pin.SE3] | None = None
) -> Array:
    """Pinocchio configurations (N, nq) of joint coordinates q (N, n) and N base poses.

    As ``pin_configuration`` row by row (identity base poses when None).
    """
    return configurations_of(robot.model, robot.base, robot.idx_q, robot.continuous, q, base_poses)


def configurations_of(
    model: pin.Model,
    base: BaseKind,
    idx_q: NDArray[np.int64],
    continuous: NDArray[np.bool_],
    q: Array,
    base_poses: Sequence[pin.SE3] | None = None,
) -> Array:
    """``pin_configurations`` from the pieces of a Robot: q (N, n) -> (N, nq)."""
    qq = np.asarray(q, dtype=float)
    x = np.tile(pin.neutral(model), (qq.shape[0], 1))
    if base_poses is not None and base == "free-flyer":
        for i, pose in enumerate(base_poses):
            x[i, :7] = pin.SE3ToXYZQUAT(pose)
    elif base_poses is not None and base == "planar":
        for i, pose in enumerate(base_poses):
            R = pose.rotation
            yaw = np.arctan2(R[1, 0], R[0, 0])  # one at a time: an array's arctan2 rounds apart
            x[i, :4] = [pose.translation[0], pose.translation[1], np.cos(yaw), np.sin(yaw)]
    cont = continuous
    x[:, idx_q[~cont]] = qq[:, ~cont]
    x[:, idx_q[cont]] = np.cos(qq[:, cont])
    x[:, idx_q[cont] + 1] = np.sin(qq[:, cont])
    return np.asarray(x)


def pin_velocity(robot: Robot, qd: Array, base_twist: Array | None = None) -> Array:
    """Pinocchio velocity (nv,) from joint rates qd (n,) and the base twist (6,) [lin; ang].

    The base twist is in the base (LOCAL) frame; a planar root keeps (vx, vy, wz).
    """
    twist = None if base_twist is None else np.asarray(base_twist)[None, :]
    v: Array = pin_velocities(robot, np.asarray(qd)[None, :], twist)[0]
    return v


def pin_velocities(robot: Robot, qd: Array, base_twist: Array | None = None) -> Array:
    """Pinocchio velocities (N, nv) of joint rates qd (N, n) and base twists (N, 6) or None."""
    rates = np.asarray(qd, dtype=float)
    if base_twist is None:
        vb = np.zeros((rates.shape[0], 6))
    else:
        vb = np.asarray(base_twist, dtype=float)
    head = {"free-flyer": vb, "planar": vb[:, [0, 1, 5]], "fixed": vb[:, :0]}[robot.base]
    return np.concatenate([head, rates], axis=1)


def embed_bases(robot: Robot, vb: Array) -> Array:
    """The 6-vectors [lin; ang] (N, 6) of N base velocities in Pinocchio's base coordinates
    (N, n_base)."""
    out = np.zeros((np.shape(vb)[0], 6))
    if robot.base == "free-flyer":
        out[:] = vb
    elif robot.base == "planar":
        out[:, [0, 1, 5]] = vb
    return out
