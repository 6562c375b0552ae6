"""Base pose, attitude and the generalised Jacobian along a motion."""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.robot.batch import base_attitude
from jerkplan.robot.report import motion_report
from tests.support.robot_helpers import polynomial_motion, robot


@pytest.mark.parametrize("name", ["planar", "ur5"])
def test_generalised_jacobian_times_qdot_matches_finite_differences_of_the_ee(name: str) -> None:
    r = robot(name)
    times = np.linspace(0.0, 1.0, 2001)
    q, qd, qdd = polynomial_motion(r.n_joints, times, seed=11)
    rep = motion_report(r, times, q, qd, qdd)
    dt = times[1] - times[0]
    fd = (rep.ee_position[2:] - rep.ee_position[:-2]) / (2 * dt)
    jv = np.einsum("nij,nj->ni", rep.jacobian[1:-1, :3], qd[1:-1])
    speed = np.abs(jv).max()
    # Central differences and the O(dt^2) base pose both err by ~ dt^2 * |d3p/dt3| ~ 1e-6 of
    # the speed here; 1e-4 is the stated bound. A Jacobian without the base term J_b H_b^-1
    # H_bm errs by tens of percent, so the bound discriminates.
    assert np.abs(fd - jv).max() < 1e-4 * speed


def _final_angle(r: object, N: int, T: float = 2.0) -> float:
    times = np.linspace(0.0, T, N + 1)
    q, qd, _ = polynomial_motion(6, times, seed=13, scale=1.5)
    return float(base_attitude(r, times, q[None], qd[None])[0, -1])  # type: ignore[arg-type]


def test_halving_the_step_changes_the_final_attitude_by_a_small_second_order_amount() -> None:
    r = robot("ur5", mass=20.0)  # a light base rotates a lot: a demanding case
    a = [_final_angle(r, N) for N in (50, 100, 200, 400)]
    e = np.abs(np.diff(a))
    order = np.log2(e[:-1] / e[1:])
    print(f"final attitude {a[-1]:.6f} rad, successive changes {e}, observed order {order}")
    assert a[-1] > 0.1  # the base really turns
    # trapezoidal exp map: order 2 (observed 2.0); 1.8 leaves margin for the pre-asymptotic
    # regime. With 100 steps per 2 s (the CLI's 50 per segment) halving changes < 1e-3 rad.
    assert np.all(order > 1.8)
    assert e[1] < 1e-3


def test_report_pose_integration_converges_on_a_finer_grid() -> None:
    r = robot("ur5", mass=20.0)
    finals = []
    for N in (40, 80, 160):
        times = np.linspace(0.0, 2.0, N + 1)
        q, qd, qdd = polynomial_motion(6, times, seed=13, scale=1.5)
        finals.append(motion_report(r, times, q, qd, qdd).base_pose[-1])
    d1 = np.abs(finals[1] - finals[0]).max()
    d2 = np.abs(finals[2] - finals[1]).max()
    # SE(3) Hermite-Magnus steps: fourth order, so the change shrinks ~16x per halving (> 10x)
    assert d2 < d1 / 10.0
    assert d2 < 1e-3


def test_batch_attitude_equals_the_report_attitude_and_handles_repeated_knots() -> None:
    r = robot("panda_arm")
    seg = np.linspace(0.0, 1.0, 30)
    times = np.concatenate([seg, seg + 1.0, seg + 2.0])  # knots repeated (dt = 0)
    q, qd, qdd = polynomial_motion(r.n_joints, times, seed=17)
    rep = motion_report(r, times, q, qd, qdd)
    P = 3
    qs, qds, qdds = np.stack([q] * P), np.stack([qd] * P), np.stack([qdd] * P)
    ang = base_attitude(r, times, qs, qds, qdds)
    assert ang.shape == (P, len(times))
    assert ang[0, 0] == 0.0
    # same fourth-order Hermite-Magnus scheme on SO(3) as the report's on SE(3) (the rotation
    # part of exp6 is exp_so3 and the angular part of the se(3) bracket is w0 x w1): equal to
    # rounding (1e-10 rad)
    np.testing.assert_allclose(ang[1], rep.base_attitude, atol=1e-10)
    knot = len(seg)
    assert ang[0, knot] == pytest.approx(ang[0, knot - 1], abs=1e-15)


def test_manipulability_uses_xy_rows_and_finds_the_dynamic_singularity() -> None:
    # Free-floating: the singular posture is the one where the "virtual manipulator" is
    # stretched (system centre of mass, joint 1 offset (0.5, 0), link 1, link 2 aligned), i.e.
    # q = (0, 0); q = (0.3, 0) is stretched only for a fixed base.
    ff, fixed = robot("planar"), robot("planar", "fixed")
    assert ff.task_rows == (0, 1)
    times = np.array([0.0, 1.0, 2.0])
    q = np.array([[0.0, 0.0], [0.3, 0.0], [0.3, 1.2]])
    zeros = np.zeros_like(q)
    w_ff = motion_report(ff, times, q, zeros, zeros).manipulability
    w_fixed = motion_report(fixed, times, q, zeros, zeros).manipulability
    # 1e-6: w = sqrt(det), so a det at rounding level (1e-16) reads ~1e-8 at an exact
    # singularity; the regular values are > 1e-2
    assert w_ff[0] < 1e-6 and w_ff[1] > 1e-2 and w_ff[2] > 1e-2
    assert w_fixed[1] < 1e-6 and w_fixed[2] > 1e-2
    assert robot("ur5").task_rows == (0, 1, 2, 3, 4, 5)
