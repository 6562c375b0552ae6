"""The report's Pinocchio path over N samples at once against one sample at a time.

`samples_dynamics`, `generalized_jacobians` and `integrate_base_pose` do every numpy step over
all samples in one array operation; each sample's result must be the one Pinocchio's own
per-state products give, to the bit (the trajectory CSV writes 15 significant digits, so a
last-bit difference can change its bytes). The references below are the per-sample recipe
written with Pinocchio's spatial algebra (``Inertia * Motion``, ``Motion.cross``) and numpy
on one sample, as the report computed it before it was batched.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from jerkplan.robot.chain import root_joint_id
from jerkplan.robot.configuration import pin_configuration, pin_velocity
from jerkplan.robot.pinocchio_dynamics import (
    generalized_jacobian,
    generalized_jacobians,
    sample_dynamics,
    samples_dynamics,
)
from jerkplan.robot.report import integrate_base_pose, motion_report
from tests.support.robot_helpers import polynomial_motion, random_states, robot

ROBOTS = ["planar", "ur5", "kinova", "double_pendulum_continuous"]


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("base", ["free-flyer", "planar", "fixed"])
def test_n_samples_at_once_are_each_sample_alone_to_the_bit(name: str, base: str) -> None:
    r = robot(name, base)  # type: ignore[arg-type]
    q, qd, qdd = random_states(r.n_joints, 9)
    many = samples_dynamics(r, q, qd, qdd)
    rng = np.random.default_rng(2)
    poses = [pin.exp6(pin.Motion(rng.normal(size=6))) for _ in range(9)]
    J, placements = generalized_jacobians(r, q, poses)
    for i in range(9):
        one = sample_dynamics(r, q[i], qd[i], qdd[i])
        for field in ("tau", "base_twist", "base_accel", "base_force", "base_moment"):
            assert getattr(many, field)[i].tobytes() == getattr(one, field).tobytes(), field
        J1, oMf = generalized_jacobian(r, q[i], poses[i])
        assert J[i].tobytes() == J1.tobytes()
        assert placements[i].homogeneous.tobytes() == oMf.homogeneous.tobytes()


@pytest.mark.parametrize("name", ROBOTS)
def test_the_free_flyer_wrench_is_pinocchios_spatial_products_to_the_bit(name: str) -> None:
    r = robot(name)
    q, qd, qdd = random_states(r.n_joints, 9)
    many = samples_dynamics(r, q, qd, qdd)
    Yb = r.model.inertias[root_joint_id(r.base)]
    for i in range(9):
        vm = pin.Motion(many.base_twist[i])
        w = Yb * pin.Motion(many.base_accel[i]) + vm.cross(Yb * vm)
        force = np.array(w.linear)
        moment = np.array(w.angular) - np.cross(np.array(Yb.lever), force)
        assert many.base_force[i].tobytes() == force.tobytes()
        assert many.base_moment[i].tobytes() == moment.tobytes()


def test_the_base_pose_steps_are_the_per_step_hermite_magnus_steps_to_the_bit() -> None:
    rng = np.random.default_rng(5)
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.0, 0.05, 60))])
    times[20] = times[19]  # a repeated knot: dt = 0
    twist, accel = rng.normal(size=(61, 6)), rng.normal(size=(61, 6))
    expected = [pin.SE3.Identity()]
    for i in range(60):
        dt = float(times[i + 1] - times[i])
        xi = 0.5 * dt * (twist[i] + twist[i + 1])
        h2 = dt * dt / 12.0
        bracket = pin.Motion(twist[i]).cross(pin.Motion(twist[i + 1]))
        xi = xi + h2 * (accel[i] - accel[i + 1]) + h2 * np.array(bracket.vector)
        expected.append(expected[-1] * pin.exp6(pin.Motion(xi)))
    poses = integrate_base_pose(times, twist, accel)
    assert len(poses) == 61
    for got, want in zip(poses, expected, strict=True):
        assert got.homogeneous.tobytes() == want.homogeneous.tobytes()


@pytest.mark.parametrize("base", ["free-flyer", "planar"])
def test_the_reports_momentum_and_end_effector_are_per_sample_pinocchio(base: str) -> None:
    # each sample's momentum and end effector from its own state and pose, one at a time; the
    # pose read back from its XYZQUAT row differs by round-off (~1e-16), so 1e-12 absolute
    # (momentum ~1 N s, positions ~1 m); a sample paired with its neighbour's pose or twist
    # errs by tens of N s
    r = robot("ur5", base)  # type: ignore[arg-type]
    times = np.linspace(0.0, 1.0, 41)
    q, qd, qdd = polynomial_motion(r.n_joints, times, seed=3)
    rep = motion_report(r, times, q, qd, qdd)
    data = r.model.createData()
    for i in range(times.size):
        pose = pin.XYZQUATToSE3(rep.base_pose[i])
        x = pin_configuration(r, q[i], pose)
        v = pin_velocity(r, qd[i], rep.base_twist[i])
        momentum = np.array(pin.computeCentroidalMomentum(r.model, data, x, v).vector)
        np.testing.assert_allclose(rep.momentum[i], momentum, rtol=0.0, atol=1e-12)
        _, oMf = generalized_jacobian(r, q[i], pose)
        np.testing.assert_allclose(rep.ee_position[i], oMf.translation, rtol=0.0, atol=1e-12)
