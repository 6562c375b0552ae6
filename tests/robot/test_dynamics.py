"""Batched dynamics against the per-sample Pinocchio recipe, and physical invariants."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from jerkplan.robot.batch import base_velocity, free_floating_dynamics
from jerkplan.robot.configuration import pin_configuration
from jerkplan.robot.pinocchio_dynamics import sample_dynamics
from jerkplan.robot.report import motion_report
from tests.support.robot_helpers import polynomial_motion, random_states, robot

ROBOTS = ["planar", "ur5", "panda_arm", "kinova", "double_pendulum_continuous"]


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / (1.0 + np.abs(b).max()))


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("base", ["free-flyer", "planar", "fixed"])
def test_batch_path_equals_per_sample_pinocchio_path(name: str, base: str) -> None:
    # 1e-9 relative to (1 + max |value|): two exact O(n) algorithms in float64; observed
    # ~1e-15. kinova and double_pendulum_continuous have continuous joints (nq = 2).
    r = robot(name, base)  # type: ignore[arg-type]
    q, qd, qdd = random_states(r.n_joints, 12)
    b = free_floating_dynamics(r, q.reshape(3, 4, -1), qd.reshape(3, 4, -1), qdd.reshape(3, 4, -1))
    assert b.tau.shape == (3, 4, r.n_joints) and b.base_moment.shape == (3, 4, 3)
    for i in range(12):
        s = sample_dynamics(r, q[i], qd[i], qdd[i])
        k = np.unravel_index(i, (3, 4))
        assert _rel(b.tau[k], s.tau) < 1e-9
        assert _rel(b.base_twist[k], s.base_twist) < 1e-9
        assert _rel(b.base_accel[k], s.base_accel) < 1e-9
        assert _rel(b.base_force[k], s.base_force) < 1e-9
        assert _rel(b.base_moment[k], s.base_moment) < 1e-9
    np.testing.assert_allclose(base_velocity(r, q, qd), b.base_twist.reshape(12, 6), atol=1e-12)


def test_planar_and_free_flyer_roots_give_the_same_torques_for_the_planar_robot() -> None:
    # The planar robot's motion never leaves the plane, so the planar root joint only removes
    # coordinates that stay zero: same torques and base wrench to rounding (rtol 1e-10).
    ff, pl = robot("planar", "free-flyer"), robot("planar", "planar")
    q, qd, qdd = random_states(2, 50, seed=5)
    a, b = free_floating_dynamics(ff, q, qd, qdd), free_floating_dynamics(pl, q, qd, qdd)
    np.testing.assert_allclose(a.tau, b.tau, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(a.base_twist, b.base_twist, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(a.base_force, b.base_force, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(a.base_moment, b.base_moment, rtol=1e-10, atol=1e-12)
    for i in range(5):
        sa, sb = sample_dynamics(ff, q[i], qd[i], qdd[i]), sample_dynamics(pl, q[i], qd[i], qdd[i])
        np.testing.assert_allclose(sa.tau, sb.tau, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("name", ["planar", "ur5", "panda_arm"])
def test_total_momentum_stays_zero_along_a_motion(name: str) -> None:
    r = robot(name)
    times = np.linspace(0.0, 2.0, 41)
    q, qd, qdd = polynomial_motion(r.n_joints, times, seed=2)
    rep = motion_report(r, times, q, qd, qdd)
    # Scale: the momentum the same joint motion would have with the base held still.
    model, data = r.model, r.model.createData()
    scale = max(
        np.abs(
            pin.computeCentroidalMomentum(
                model, data, pin_configuration(r, q[i]), np.concatenate([np.zeros(r.n_base), qd[i]])
            ).vector
        ).max()
        for i in range(len(times))
    )
    assert scale > 1e-3  # the motion really moves mass
    # 1e-10 relative: zero momentum is solved exactly at each sample (rounding only)
    assert np.abs(rep.momentum).max() < 1e-10 * scale


def test_a_very_heavy_spacecraft_gives_the_fixed_base_torques() -> None:
    # Base motion is O(m_arm / m_base): with 1e9 kg the torques are the fixed-base ones to
    # ~1e-8 relative; 1e-6 is the stated bound. With 1e3 kg they must differ clearly (> 1e-3),
    # so the test would catch a path that ignored the base motion altogether.
    heavy = robot("ur5", mass=1e9)
    light = robot("ur5", mass=1e3)
    fixed = robot("ur5", "fixed")
    q, qd, qdd = random_states(6, 20, seed=9)
    t_heavy = free_floating_dynamics(heavy, q, qd, qdd).tau
    t_light = free_floating_dynamics(light, q, qd, qdd).tau
    data = fixed.model.createData()
    t_fixed = np.array([pin.rnea(fixed.model, data, q[i], qd[i], qdd[i]) for i in range(20)])
    scale = np.abs(t_fixed).max()
    assert np.abs(t_heavy - t_fixed).max() < 1e-6 * scale
    assert np.abs(t_light - t_fixed).max() > 1e-3 * scale
    for i in range(3):
        s = sample_dynamics(heavy, q[i], qd[i], qdd[i])
        assert np.abs(s.tau - t_fixed[i]).max() < 1e-6 * scale


def test_arm_wrench_on_a_free_base_equals_the_base_momentum_rate() -> None:
    # Batch computes the wrench from the joints at the base; the reference from the base body's
    # momentum rate I a + v x* I v. Equal to rounding (rtol 1e-9) for a free-flying base.
    r = robot("panda_arm")
    q, qd, qdd = random_states(r.n_joints, 10, seed=4)
    b = free_floating_dynamics(r, q, qd, qdd)
    Y = r.model.inertias[1]
    for i in range(10):
        v, a = pin.Motion(b.base_twist[i]), pin.Motion(b.base_accel[i])
        w = Y * a + v.cross(Y * v)
        np.testing.assert_allclose(b.base_force[i], w.linear, rtol=1e-9, atol=1e-9)
        moment = w.angular - np.cross(Y.lever, w.linear)
        np.testing.assert_allclose(b.base_moment[i], moment, rtol=1e-9, atol=1e-9)
