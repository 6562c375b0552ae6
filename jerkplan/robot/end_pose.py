"""The end effector's pose on a free-floating base, for batches of configurations.

Forward kinematics in the base frame (the joint frames of ``Chain``, composed as Pinocchio
composes ``oMi``), the whole system's centre of mass in the base frame, and the end pose in
the inertial frame at the end of a motion:

with zero momentum the system's centre of mass stays where it was at t = 0, so a base whose
frame starts at the inertial origin (identity pose) is at ``p_b = c(q0) - R c(q)`` once its
rotation is ``R`` and the joints are at ``q``; the end effector is then at
``p_b + R p_ee(q)`` with rotation ``R R_ee(q)``. Only the rotation depends on the path (it is
integrated from the base's angular velocity along the motion); the position follows from it
exactly, no integration of the base's linear velocity needed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.robot.chain import root_joint_id
from jerkplan.robot.model import Robot
from jerkplan.robot.vec3 import exp_so3, rotation_angle

Array = NDArray[np.float64]

GoalFrame = Literal["inertial", "spacecraft"]
"""``inertial``: the base's frame at t = 0; ``spacecraft``: the base's frame, moving with it."""


@dataclass(frozen=True)
class PoseTarget:
    """An end-effector target.

    Attributes:
        frame: the frame ``position`` and ``rotation`` are given in (`GoalFrame`).
        position: shape (3,), m.
        rotation: shape (3, 3), or None when only the position is asked for.
        axes: shape (k,), the position coordinates compared (x, y for a planar robot: 0, 1).
        position_tolerance: m, largest distance counted as reached.
        orientation_tolerance: rad, largest rotation angle counted as reached.
    """

    frame: GoalFrame
    position: Array
    rotation: Array | None
    axes: NDArray[np.int64]
    position_tolerance: float
    orientation_tolerance: float


@dataclass(frozen=True)
class ArmPoses:
    """Forward kinematics of B configurations in the base frame.

    Attributes:
        ee_position: shape (B, 3), m, end-effector frame origin.
        ee_rotation: shape (B, 3, 3), its rotation.
        com: shape (B, 3), m, centre of mass of the whole system (base, spacecraft and arm).
    """

    ee_position: Array
    ee_rotation: Array
    com: Array


def _axis_rotations(axis: Array, angle: Array) -> Array:
    """Rotations about a unit ``axis`` (3,) by ``angle`` (B,): (B, 3, 3)."""
    return exp_so3(angle[:, None] * axis[None, :])


def arm_poses(robot: Robot, q: Array) -> ArmPoses:
    """End-effector pose and system centre of mass in the base frame, q (B, n) -> `ArmPoses`.

    A Python loop over joints only; every joint's frame is one batched product over B.
    """
    q = np.atleast_2d(np.asarray(q, dtype=np.float64))
    ch, B = robot.chain, q.shape[0]
    R: list[Array] = []
    p: list[Array] = []
    weighted = np.broadcast_to(ch.base_mass * ch.base_com, (B, 3)).copy()
    for k in range(ch.n):
        parent = int(ch.parent[k])
        RP = np.broadcast_to(np.eye(3), (B, 3, 3)) if parent < 0 else R[parent]
        pP = np.zeros((B, 3)) if parent < 0 else p[parent]
        placed = RP @ ch.place_rot[k]  # (B, 3, 3)
        if ch.revolute[k]:
            Rk = placed @ _axis_rotations(ch.axis[k], q[:, k])
            pk = pP + RP @ ch.place_pos[k]
        else:
            Rk = placed
            pk = pP + RP @ ch.place_pos[k] + (placed @ ch.axis[k]) * q[:, k, None]
        R.append(Rk)
        p.append(pk)
        weighted += ch.mass[k] * (pk + Rk @ ch.com[k])
    frame = robot.model.frames[robot.ee_frame_id]
    joint = int(frame.parentJoint) - root_joint_id(robot.base) - 1
    placement = frame.placement
    if joint < 0:  # a frame on the base itself
        Rf = np.broadcast_to(placement.rotation, (B, 3, 3)).copy()
        pf = np.broadcast_to(placement.translation, (B, 3)).copy()
    else:
        Rf = R[joint] @ placement.rotation
        pf = p[joint] + R[joint] @ placement.translation
    total = ch.base_mass + float(ch.mass.sum())
    return ArmPoses(ee_position=pf, ee_rotation=Rf, com=weighted / total)


@dataclass(frozen=True)
class EndPose:
    """The end effector's pose at the end of B motions, inertial frame.

    Attributes:
        position: shape (B, 3), m.
        rotation: shape (B, 3, 3).
        base_position: shape (B, 3), m, the base frame's origin.
        base_rotation: shape (B, 3, 3).
    """

    position: Array
    rotation: Array
    base_position: Array
    base_rotation: Array


def end_pose(robot: Robot, q_start: Array, q_end: Array, base_rotation: Array) -> EndPose:
    """The inertial end-effector pose of motions from ``q_start`` (n,) to ``q_end`` (B, n)
    whose base has turned by ``base_rotation`` (B, 3, 3) (identity for a fixed base).

    Zero momentum: the system's centre of mass stays at ``c(q_start)`` (module docstring).
    """
    start = arm_poses(robot, np.asarray(q_start, dtype=np.float64)[None, :])
    end = arm_poses(robot, q_end)
    R = np.asarray(base_rotation, dtype=np.float64)
    if robot.base == "fixed":
        base_position = np.zeros_like(end.com)
        R = np.broadcast_to(np.eye(3), R.shape).copy()
    else:
        base_position = start.com - (R @ end.com[..., None])[..., 0]
    return EndPose(
        position=base_position + (R @ end.ee_position[..., None])[..., 0],
        rotation=R @ end.ee_rotation,
        base_position=base_position,
        base_rotation=R,
    )


def pose_errors(target: PoseTarget, position: Array, rotation: Array) -> Array:
    """Distance (m) and rotation angle (rad) from ``target``, shape (B, 2), of poses
    ``position`` (B, 3) and ``rotation`` (B, 3, 3) in the target's frame (angle 0 when the
    target has no orientation)."""
    distance = np.linalg.norm(position[:, target.axes] - target.position[target.axes], axis=1)
    if target.rotation is None:
        angle = np.zeros(position.shape[0])
    else:
        angle = rotation_angle(target.rotation.T @ rotation)
    return np.stack([distance, angle], axis=1)


def target_errors(
    robot: Robot, target: PoseTarget, q_start: Array, q_end: Array, base_rotation: Array
) -> Array:
    """`pose_errors` of the end poses of B motions (`end_pose`), shape (B, 2): the target's
    frame is the inertial one, or the base's at the end (``spacecraft``: the arm's own
    kinematics, whatever the base did)."""
    if target.frame == "spacecraft":
        arm = arm_poses(robot, q_end)
        return pose_errors(target, arm.ee_position, arm.ee_rotation)
    pose = end_pose(robot, q_start, q_end, base_rotation)
    return pose_errors(target, pose.position, pose.rotation)


def rpy_rotation(rpy: Array) -> Array:
    """Rotation (3, 3) of roll, pitch, yaw (rad) about fixed x, y, z: Rz(y) Ry(p) Rx(r)."""
    return np.asarray(pin.rpy.rpyToMatrix(np.asarray(rpy, dtype=np.float64)))


def quaternion_rotation(xyzw: Array) -> Array:
    """Rotation (3, 3) of a quaternion [x, y, z, w] (normalised here; nonzero)."""
    x, y, z, w = np.asarray(xyzw, dtype=np.float64) / np.linalg.norm(xyzw)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
