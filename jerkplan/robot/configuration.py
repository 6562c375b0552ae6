"""Conversions between jerkplan's joint coordinates and Pinocchio's q and v."""

from __future__ import annotations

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
    x = pin.neutral(model)
    if base_pose is not None and base == "free-flyer":
        x[:7] = pin.SE3ToXYZQUAT(base_pose)
    elif base_pose is not None and base == "planar":
        R = base_pose.rotation
        yaw = np.arctan2(R[1, 0], R[0, 0])
        x[:4] = [base_pose.translation[0], base_pose.translation[1], np.cos(yaw), np.sin(yaw)]
    qq = np.asarray(q, dtype=float)
    cont = continuous
    x[idx_q[~cont]] = qq[~cont]
    x[idx_q[cont]] = np.cos(qq[cont])
    x[idx_q[cont] + 1] = np.sin(qq[cont])
    return np.asarray(x)


def pin_velocity(robot: Robot, qd: Array, base_twist: Array | None = None) -> Array:
    """Pinocchio velocity (nv,) from joint rates qd (n,) and the base twist (6,) [lin; ang].

    The base twist is in the base (LOCAL) frame; a planar root keeps (vx, vy, wz).
    """
    vb = np.zeros(6) if base_twist is None else np.asarray(base_twist, dtype=float)
    head = {"free-flyer": vb, "planar": vb[[0, 1, 5]], "fixed": vb[:0]}[robot.base]
    return np.concatenate([head, np.asarray(qd, dtype=float)])


def embed_base(robot: Robot, vb: Array) -> Array:
    """The 6-vector [lin; ang] of a base velocity in Pinocchio's base coordinates (n_base,)."""
    out = np.zeros(6)
    if robot.base == "free-flyer":
        out[:] = vb
    elif robot.base == "planar":
        out[[0, 1, 5]] = vb
    return out
