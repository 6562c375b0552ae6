"""Per-sample free-floating dynamics with Pinocchio: the recipe of docs/method.md section 7.2.

For reports and tests (the GA uses ``batch``): Pinocchio is called once a sample for what it
computes per state; everything else is one array operation over the samples.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.robot.chain import root_joint_id
from jerkplan.robot.configuration import (
    embed_bases,
    pin_configuration,
    pin_configurations,
    pin_velocities,
)
from jerkplan.robot.model import Robot

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SampleDynamics:
    """Free-floating inverse dynamics of one sample, or of N (zero momentum, zero gravity).

    Attributes (shapes of one sample; N samples have a leading axis N):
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

    `samples_dynamics` of that one sample.
    """
    many = samples_dynamics(
        robot, np.asarray(q)[None, :], np.asarray(qd)[None, :], np.asarray(qdd)[None, :], data
    )
    return SampleDynamics(
        many.tau[0], many.base_twist[0], many.base_accel[0], many.base_force[0], many.base_moment[0]
    )


def _symmetric(M: Array) -> Array:
    """The symmetric matrices (N, nv, nv) whose upper triangles are those of ``M`` (CRBA's)."""
    return np.triu(M) + np.swapaxes(np.triu(M, 1), -1, -2)


def _times(A: Array, x: Array) -> Array:
    """``A[i] @ x[i]`` for A (N, r, c) and x (N, c): (N, r), as one matrix-vector product each."""
    return (A @ x[..., None])[..., 0]


def _solve(A: Array, b: Array) -> Array:
    """``solve(A[i], b[i])`` for A (N, r, r) and b (N, r): (N, r)."""
    x: Array = np.linalg.solve(A, b[..., None])[..., 0].astype(np.float64, copy=False)
    return x


def samples_dynamics(
    robot: Robot, q: Array, qd: Array, qdd: Array, data: pin.Data | None = None
) -> SampleDynamics:
    """Torques and base reaction at N states q, qd, qdd (each shape (N, n), SI units).

    Recipe: M = crba; v_b = -H_b^-1 H_bm qd; c = nonLinearEffects(q, [v_b; qd]);
    a_b = -H_b^-1 (H_bm qdd + c_b); tau = H_bm^T a_b + H_m qdd + c_m. The reaction on a
    free-flying base is the base body's momentum rate I_b a_b + v_b x* I_b v_b. A planar or
    fixed base is constrained, so there the arm's wrench is read from the forces transmitted
    through the joints attached to the base (``rnea``'s ``data.f``).

    Pinocchio is called once a sample for what it computes per state (crba, nonLinearEffects,
    rnea); every other step is one array operation over the N samples, each sample's result
    the same to the bit as the one-sample computation.
    """
    model = robot.model
    data = model.createData() if data is None else data
    X = pin_configurations(robot, q)
    qd = np.asarray(qd, dtype=float)
    qdd = np.asarray(qdd, dtype=float)
    N = X.shape[0]
    nb = robot.n_base
    root = root_joint_id(robot.base)
    if nb == 0:
        V = pin_velocities(robot, qd)
        tau = np.array([pin.rnea(model, data, X[i], V[i], qdd[i]) for i in range(N)])
        tau = tau.reshape(N, -1)
        vb6 = np.zeros((N, 6))
        ab6 = np.zeros((N, 6))
    else:
        M = _symmetric(np.array([pin.crba(model, data, x) for x in X]))
        Hb, Hbm, Hm = M[:, :nb, :nb], M[:, :nb, nb:], M[:, nb:, nb:]
        vb = -_solve(Hb, _times(Hbm, qd))
        c = np.array(
            [
                pin.nonLinearEffects(model, data, X[i], np.concatenate([vb[i], qd[i]]))
                for i in range(N)
            ]
        )
        ab = -_solve(Hb, _times(Hbm, qdd) + c[:, :nb])
        tau = _times(np.swapaxes(Hbm, -1, -2), ab) + _times(Hm, qdd) + c[:, nb:]
        vb6 = embed_bases(robot, vb)
        ab6 = embed_bases(robot, ab)
    Yb = model.inertias[root]
    lever = np.array(Yb.lever)
    if robot.base == "free-flyer":
        # I_b a_b + v_b x* (I_b v_b), as Pinocchio's Inertia and Motion products compute it
        inertia = np.array(Yb.inertia)
        force_a, moment_a = _inertia_times(Yb.mass, lever, inertia, ab6)
        force_v, moment_v = _inertia_times(Yb.mass, lever, inertia, vb6)
        w = vb6[:, 3:]
        linear = force_a + np.cross(w, force_v)
        angular = moment_a + (np.cross(w, moment_v) + np.cross(vb6[:, :3], force_v))
    else:
        wrench = np.empty((N, 6))
        V = pin_velocities(robot, qd, vb6)
        for i in range(N):
            a_full = np.concatenate([ab6[i, [0, 1, 5]] if nb == 3 else ab6[i, :0], qdd[i]])
            pin.rnea(model, data, X[i], V[i], a_full)
            f = pin.Force.Zero()
            for j in range(root + 1, model.njoints):
                if model.parents[j] == root:
                    f = f - data.liMi[j].act(data.f[j])
            wrench[i] = f.vector
        linear, angular = wrench[:, :3], wrench[:, 3:]
    force = np.array(linear)
    moment = angular - np.cross(lever, force)
    return SampleDynamics(tau, vb6, ab6, force, moment)


def _inertia_times(mass: float, lever: Array, inertia: Array, motion: Array) -> tuple[Array, Array]:
    """Pinocchio's ``Inertia * Motion`` for N motions (N, 6): the force's linear and angular
    parts (N, 3) each, ``f = m (v - c x w)``, ``n = I w + c x f`` (I about the centre of mass
    c, the sums in Pinocchio's order)."""
    w = motion[:, 3:]
    f = mass * (motion[:, :3] - np.cross(lever, w))
    Iw = np.stack(
        [
            inertia[0, 0] * w[:, 0] + inertia[0, 1] * w[:, 1] + inertia[0, 2] * w[:, 2],
            inertia[1, 0] * w[:, 0] + inertia[1, 1] * w[:, 1] + inertia[1, 2] * w[:, 2],
            inertia[2, 0] * w[:, 0] + inertia[2, 1] * w[:, 1] + inertia[2, 2] * w[:, 2],
        ],
        axis=1,
    )
    return f, Iw + np.cross(lever, f)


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


def generalized_jacobians(
    robot: Robot, q: Array, base_poses: Sequence[pin.SE3], data: pin.Data | None = None
) -> tuple[Array, list[pin.SE3]]:
    """`generalized_jacobian` of N samples: q (N, n), N base poses -> (N, 6, n) and N placements."""
    X = pin_configurations(robot, q, base_poses)
    return generalized_jacobians_at(robot.model, X, robot.ee_frame_id, robot.n_base, data)


def generalized_jacobian_at(
    model: pin.Model, x: Array, frame_id: int, n_base: int, data: pin.Data | None = None
) -> tuple[Array, pin.SE3]:
    """``generalized_jacobian`` of frame ``frame_id`` at Pinocchio configuration x (nq,), for a
    model whose first ``n_base`` velocity coordinates are the base's (usable before a Robot
    exists)."""
    J, placements = generalized_jacobians_at(model, np.asarray(x)[None, :], frame_id, n_base, data)
    return J[0], placements[0]


def generalized_jacobians_at(
    model: pin.Model, X: Array, frame_id: int, n_base: int, data: pin.Data | None = None
) -> tuple[Array, list[pin.SE3]]:
    """``generalized_jacobian_at`` of N configurations X (N, nq): (N, 6, n), N placements.

    Pinocchio is called once a configuration (its Jacobians, frame placement and CRBA); the
    solve and the products are one array operation over the N.
    """
    data = model.createData() if data is None else data
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    J = np.empty((X.shape[0], 6, model.nv))
    M = np.empty((X.shape[0], model.nv, model.nv)) if n_base else None
    placements: list[pin.SE3] = []
    for i, x in enumerate(X):
        pin.computeJointJacobians(model, data, x)
        pin.updateFramePlacements(model, data)
        J[i] = pin.getFrameJacobian(model, data, frame_id, frame)
        placements.append(pin.SE3(data.oMf[frame_id]))
        if M is not None:
            M[i] = pin.crba(model, data, x)
    nb = n_base
    if M is None:
        return J, placements
    M = _symmetric(M)
    Jg = J[:, :, nb:] - J[:, :, :nb] @ np.linalg.solve(M[:, :nb, :nb], M[:, :nb, nb:])
    return Jg, placements
