"""Per-sample free-floating dynamics with Pinocchio: the recipe of docs/method.md section 7.2.

One Python call per sample: use it for reports and tests; the GA uses ``batch``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.robot.chain import root_joint_id
from jerkplan.robot.configuration import embed_base, pin_configuration, pin_velocity
from jerkplan.robot.model import Robot

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SampleDynamics:
    """Free-floating inverse dynamics of one sample (zero momentum, zero gravity).

    Attributes:
        tau: shape (n,), joint torques, N m (N for prismatic joints).
        base_twist: shape (6,), base velocity [linear m/s; angular rad/s], base (LOCAL) frame.
        base_accel: shape (6,), its time derivative (the LOCAL spatial acceleration).
        base_force: shape (3,), N, force the arm applies to the base, base axes.
        base_moment: shape (3,), N m, moment the arm applies, about the base's centre of mass.
    """

    tau: Array
    base_twist: Array
    base_accel: Array
    base_force: Array
    base_moment: Array


def sample_dynamics(
    robot: Robot, q: Array, qd: Array, qdd: Array, data: pin.Data | None = None
) -> SampleDynamics:
    """Torques and base reaction at one state q, qd, qdd (each shape (n,), SI units).

    Recipe: M = crba; v_b = -H_b^-1 H_bm qd; c = nonLinearEffects(q, [v_b; qd]);
    a_b = -H_b^-1 (H_bm qdd + c_b); tau = H_bm^T a_b + H_m qdd + c_m. The reaction on a
    free-flying base is the base body's momentum rate I_b a_b + v_b x* I_b v_b. A planar or
    fixed base is constrained, so there the arm's wrench is read from the forces transmitted
    through the joints attached to the base (``rnea``'s ``data.f``).
    """
    model = robot.model
    data = model.createData() if data is None else data
    x = pin_configuration(robot, q)
    qd = np.asarray(qd, dtype=float)
    qdd = np.asarray(qdd, dtype=float)
    nb = robot.n_base
    root = root_joint_id(robot.base)
    if nb == 0:
        tau = np.array(pin.rnea(model, data, x, pin_velocity(robot, qd), qdd))
        vb6 = np.zeros(6)
        ab6 = np.zeros(6)
    else:
        M = np.array(pin.crba(model, data, x))
        M = np.triu(M) + np.triu(M, 1).T
        Hb, Hbm, Hm = M[:nb, :nb], M[:nb, nb:], M[nb:, nb:]
        vb = -np.linalg.solve(Hb, Hbm @ qd)
        c = np.array(pin.nonLinearEffects(model, data, x, np.concatenate([vb, qd])))
        ab = -np.linalg.solve(Hb, Hbm @ qdd + c[:nb])
        tau = Hbm.T @ ab + Hm @ qdd + c[nb:]
        vb6 = embed_base(robot, vb)
        ab6 = embed_base(robot, ab)
    Yb = model.inertias[root]
    if robot.base == "free-flyer":
        vm = pin.Motion(vb6)
        w = Yb * pin.Motion(ab6) + vm.cross(Yb * vm)
    else:
        a_full = np.concatenate([ab6[[0, 1, 5]] if nb == 3 else ab6[:0], qdd])
        pin.rnea(model, data, x, pin_velocity(robot, qd, vb6), a_full)
        w = pin.Force.Zero()
        for j in range(root + 1, model.njoints):
            if model.parents[j] == root:
                w = w - data.liMi[j].act(data.f[j])
    force = np.array(w.linear)
    moment = np.array(w.angular) - np.cross(np.array(Yb.lever), force)
    return SampleDynamics(tau, vb6, ab6, force, moment)


def generalized_jacobian(
    robot: Robot, q: Array, base_pose: pin.SE3 | None = None, data: pin.Data | None = None
) -> tuple[Array, pin.SE3]:
    """Generalised Jacobian J_g = J_m - J_b H_b^-1 H_bm of the end-effector frame.

    Args:
        q: shape (n,), joint coordinates.
        base_pose: base placement in the inertial frame (default identity).

    Returns:
        J_g of shape (6, n), LOCAL_WORLD_ALIGNED [linear; angular] rows, so that the
        end-effector velocity is J_g qd under zero momentum; and the frame's placement in the
        inertial frame.
    """
    x = pin_configuration(robot, q, base_pose)
    return generalized_jacobian_at(robot.model, x, robot.ee_frame_id, robot.n_base, data)


def generalized_jacobian_at(
    model: pin.Model, x: Array, frame_id: int, n_base: int, data: pin.Data | None = None
) -> tuple[Array, pin.SE3]:
    """``generalized_jacobian`` of frame ``frame_id`` at Pinocchio configuration x (nq,), for a
    model whose first ``n_base`` velocity coordinates are the base's (usable before a Robot
    exists)."""
    data = model.createData() if data is None else data
    pin.computeJointJacobians(model, data, x)
    pin.updateFramePlacements(model, data)
    J = np.array(
        pin.getFrameJacobian(model, data, frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    )
    oMf = pin.SE3(data.oMf[frame_id])
    nb = n_base
    if nb == 0:
        return J, oMf
    M = np.array(pin.crba(model, data, x))
    M = np.triu(M) + np.triu(M, 1).T
    Jg = J[:, nb:] - J[:, :nb] @ np.linalg.solve(M[:nb, :nb], M[:nb, nb:])
    return Jg, oMf
