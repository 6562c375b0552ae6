"""Both dynamics paths against a hand-derived Lagrangian model of the planar 2-DOF space robot.

The reference (``tests.support.robot_helpers.lagrangian_dynamics``) uses numpy only.
"""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.robot.batch import free_floating_dynamics
from jerkplan.robot.pinocchio_dynamics import sample_dynamics
from tests.support.robot_helpers import lagrangian_dynamics, mass_matrix, robot


@pytest.mark.parametrize("base", ["free-flyer", "planar"])
def test_both_paths_match_the_hand_derived_lagrangian_model(base: str) -> None:
    # rtol 1e-9: both sides are exact formulas evaluated in float64 (complex-step derivative
    # included); observed agreement is ~1e-14, so 1e-9 leaves room only for rounding.
    r = robot("planar", base)  # type: ignore[arg-type]
    rng = np.random.default_rng(7)
    for _ in range(20):
        Q = np.concatenate([rng.normal(size=2), rng.uniform(-np.pi, np.pi, 3)])
        qd, qdd = rng.normal(size=2), rng.normal(size=2)
        ref = lagrangian_dynamics(Q, qd, qdd)
        batch = free_floating_dynamics(r, Q[3:], qd, qdd)
        pin_ = sample_dynamics(r, Q[3:], qd, qdd)
        for got in (batch, pin_):
            scale_tau = np.abs(ref["tau"]).max() + 1e-3
            np.testing.assert_allclose(got.tau, ref["tau"], rtol=1e-9, atol=1e-9 * scale_tau)
            np.testing.assert_allclose(got.base_twist[5], ref["w"], rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(got.base_accel[5], ref["wd"], rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(got.base_twist[:2], ref["v_local"], rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(got.base_accel[:2], ref["a_local"], rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(got.base_force[:2], ref["force"], rtol=1e-9, atol=1e-10)
            np.testing.assert_allclose(got.base_moment[2], ref["moment_z"], rtol=1e-9, atol=1e-10)
            # planar motion: nothing out of the plane
            np.testing.assert_allclose(got.base_twist[2:5], 0.0, atol=1e-12)
            np.testing.assert_allclose(got.base_force[2], 0.0, atol=1e-10)
            np.testing.assert_allclose(got.base_moment[:2], 0.0, atol=1e-10)


def test_the_hand_model_conserves_momentum_of_its_own_solution() -> None:
    # guard of the reference itself: the zero-momentum base rate makes the generalised base
    # momentum M_b Q_dot vanish to rounding (atol 1e-12 on momenta of order 10 kg m/s).
    rng = np.random.default_rng(3)
    Q = rng.uniform(-1, 1, 5)
    qd = rng.normal(size=2)
    M = mass_matrix(Q)
    vb = -np.linalg.solve(M[:3, :3], M[:3, 3:] @ qd)
    np.testing.assert_allclose(M[:3] @ np.concatenate([vb, qd]), 0.0, atol=1e-12)
