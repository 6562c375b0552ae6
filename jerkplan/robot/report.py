"""Per-sample motion report with Pinocchio: torques, base pose, reaction, Jacobian, momentum."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.robot.configuration import pin_configurations, pin_velocities
from jerkplan.robot.manipulability import manipulability
from jerkplan.robot.model import Robot
from jerkplan.robot.pinocchio_dynamics import generalized_jacobians, samples_dynamics
from jerkplan.robot.vec3 import rotation_angle

Array = NDArray[np.float64]


@dataclass(frozen=True)
class MotionReport:
    """Everything the outputs show about one motion of N samples (SI units, rad).

    Attributes:
        times: shape (N,), s.
        tau: shape (N, n), joint torques.
        base_twist: shape (N, 6), [m/s; rad/s], base (LOCAL) frame.
        base_pose: shape (N, 7), [px, py, pz, qx, qy, qz, qw], inertial frame, identity at t0
            (fourth-order Hermite-Magnus integration of the base twist, see
            ``integrate_base_pose``).
        base_force: shape (N, 3), N, the arm's force on the base, base axes.
        base_moment: shape (N, 3), N m, the arm's moment about the base centre of mass.
        base_attitude: shape (N,), rad, angle of the base rotation from its start.
        ee_position: shape (N, 3), m, end-effector frame origin, inertial frame.
        jacobian: shape (N, 6, n), generalised Jacobian, LOCAL_WORLD_ALIGNED [lin; ang].
        manipulability: shape (N,), sqrt(det(J J^T)) over ``robot.task_rows``.
        momentum: shape (N, 6), [N s; N m s], total centroidal momentum (should be ~0).
    """

    times: Array
    tau: Array
    base_twist: Array
    base_pose: Array
    base_force: Array
    base_moment: Array
    base_attitude: Array
    ee_position: Array
    jacobian: Array
    manipulability: Array
    momentum: Array


def integrate_base_pose(
    times: Array, base_twist: Array, base_accel: Array | None = None
) -> list[pin.SE3]:
    """Base placements from identity: M_{i+1} = M_i exp6(xi_i).

    ``base_twist`` (N, 6) is LOCAL, ``base_accel`` (N, 6) its time derivative or None. Without
    it, xi_i = dt (v_i + v_{i+1}) / 2 (trapezoidal, second order, local error O(dt^3)); with it,
    the fourth-order Hermite-Magnus step xi_i = dt (v_i + v_{i+1}) / 2
    + dt^2 (a_i - a_{i+1}) / 12 + dt^2 [v_i, v_{i+1}] / 12 (local error O(dt^5)), with
    [., .] the se(3) bracket (Pinocchio's ``Motion.cross``, here over all steps at once).
    Steps with dt = 0 (repeated knots) leave the pose unchanged. The steps are one array
    operation; their composition is sequential (one ``exp6`` and product a step).
    """
    dt = np.diff(np.asarray(times, dtype=float))[:, None]  # (N-1, 1)
    v0, v1 = base_twist[:-1], base_twist[1:]
    xi = 0.5 * dt * (v0 + v1)
    if base_accel is not None:
        h2 = dt * dt / 12.0
        bracket = np.concatenate(
            [
                np.cross(v0[:, 3:], v1[:, :3]) + np.cross(v0[:, :3], v1[:, 3:]),
                np.cross(v0[:, 3:], v1[:, 3:]),
            ],
            axis=1,
        )
        xi = xi + h2 * (base_accel[:-1] - base_accel[1:]) + h2 * bracket
    poses = [pin.SE3.Identity()]
    for step in xi:
        poses.append(poses[-1] * pin.exp6(pin.Motion(step)))
    return poses


def motion_report(robot: Robot, times: Array, q: Array, qd: Array, qdd: Array) -> MotionReport:
    """Report of a motion sampled at ``times`` (N,) with q, qd, qdd of shape (N, n).

    The reference path (the GA uses ``batch``): Pinocchio once a sample for what it computes
    per state (`samples_dynamics`, `generalized_jacobians`, the centroidal momentum, each
    step of the base pose), every other step one array operation over the samples.
    """
    model = robot.model
    data = model.createData()
    N, n = np.shape(q)
    dyn = samples_dynamics(robot, q, qd, qdd, data)
    twist = dyn.base_twist
    poses = integrate_base_pose(np.asarray(times, dtype=float), twist, dyn.base_accel)
    J, placements = generalized_jacobians(robot, q, poses, data)
    X = pin_configurations(robot, q, poses)
    V = pin_velocities(robot, qd, twist)
    mom = np.array(
        [pin.computeCentroidalMomentum(model, data, X[i], V[i]).vector for i in range(N)]
    )
    rot = np.array([M.rotation for M in poses]).reshape(N, 3, 3)
    return MotionReport(
        times=np.asarray(times, dtype=float),
        tau=dyn.tau.reshape(N, n),
        base_twist=twist,
        base_pose=np.array([pin.SE3ToXYZQUAT(M) for M in poses]).reshape(N, 7),
        base_force=dyn.base_force,
        base_moment=dyn.base_moment,
        base_attitude=rotation_angle(rot),
        ee_position=np.array([oMf.translation for oMf in placements]).reshape(N, 3),
        jacobian=J,
        manipulability=manipulability(J, robot.task_rows),
        momentum=mom.reshape(N, 6),
    )
