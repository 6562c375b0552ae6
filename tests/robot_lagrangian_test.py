"""Both dynamics paths against a hand-derived Lagrangian model of the planar 2-DOF space robot.

The reference uses numpy only: generalised coordinates Q = (x, y, theta, q1, q2) of the 40 kg
base and the two links (method.md section 6), the mass matrix from the kinetic energy of the
three bodies, the Coriolis/centrifugal vector from the exact derivative of the mass matrix
(complex-step differentiation, exact to rounding), and the zero-momentum solve.
"""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.robot.batch import free_floating_dynamics
from jerkplan.robot.pinocchio_dynamics import sample_dynamics
from tests.robot_helpers import robot

M0, I0 = 40.0, 6.67
M1, I1 = 4.0, 0.33
M2, I2 = 3.0, 0.25
MASSES = (M0, M1, M2)
INERTIAS = (I0, I1, I2)


def _jacobians(Q: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Jacobians (2, 5) of the three centres of mass and (5,) of the three body angles."""
    th, q1, q2 = Q[2], Q[3], Q[4]
    p1, p2 = th + q1, th + q1 + q2
    dth_j1 = np.array([-0.5 * np.sin(th), 0.5 * np.cos(th)])  # d/dtheta of R(theta) (0.5, 0)
    du1 = np.array([-np.sin(p1), np.cos(p1)])
    du2 = np.array([-np.sin(p2), np.cos(p2)])
    J0 = np.zeros((2, 5), dtype=Q.dtype)
    J0[:, 0:2] = np.eye(2)
    J1 = np.zeros((2, 5), dtype=Q.dtype)
    J1[:, 0:2] = np.eye(2)
    J1[:, 2] = dth_j1 + 0.5 * du1
    J1[:, 3] = 0.5 * du1
    J2 = np.zeros((2, 5), dtype=Q.dtype)
    J2[:, 0:2] = np.eye(2)
    J2[:, 2] = dth_j1 + 1.0 * du1 + 0.5 * du2
    J2[:, 3] = 1.0 * du1 + 0.5 * du2
    J2[:, 4] = 0.5 * du2
    W = [np.array([0, 0, 1, 0, 0.0]), np.array([0, 0, 1, 1, 0.0]), np.array([0, 0, 1, 1, 1.0])]
    return [J0, J1, J2], W


def mass_matrix(Q: np.ndarray) -> np.ndarray:
    """M(Q) (5, 5) from T = 1/2 sum m |c_dot|^2 + 1/2 sum I phi_dot^2."""
    Jc, W = _jacobians(Q)
    M = np.zeros((5, 5), dtype=Q.dtype)
    for m, i, J, w in zip(MASSES, INERTIAS, Jc, W, strict=True):
        M = M + m * J.T @ J + i * np.outer(w, w)
    return M


def dmass(Q: np.ndarray) -> np.ndarray:
    """dM/dQ_k (5, 5, 5) by complex-step differentiation (no subtractive cancellation)."""
    h = 1e-30
    out = np.empty((5, 5, 5))
    for k in range(5):
        Qc = Q.astype(complex)
        Qc[k] += 1j * h
        out[:, :, k] = mass_matrix(Qc).imag / h
    return out


def lagrangian_dynamics(Q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> dict[str, np.ndarray]:
    """Zero-momentum free-floating dynamics of the hand model at base pose Q[:3]."""
    M = mass_matrix(Q)
    dM = dmass(Q)
    Mb, Mbm = M[:3, :3], M[:3, 3:]
    vb = -np.linalg.solve(Mb, Mbm @ qd)  # (x_dot, y_dot, theta_dot), world frame
    Qd = np.concatenate([vb, qd])
    Mdot = dM @ Qd
    c = Mdot @ Qd - 0.5 * np.einsum("i,ijk,j->k", Qd, dM, Qd)
    ab = -np.linalg.solve(Mb, Mbm @ qdd + c[:3])
    tau = Mbm.T @ ab + M[3:, 3:] @ qdd + c[3:]
    th, w, wd = Q[2], vb[2], ab[2]
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    Rd = w * np.array([[-np.sin(th), -np.cos(th)], [np.cos(th), -np.sin(th)]])
    v_local = R.T @ vb[:2]
    a_local = R.T @ ab[:2] + Rd.T @ vb[:2]  # d/dt of the LOCAL linear velocity
    return {
        "tau": tau,
        "w": np.array(w),
        "wd": np.array(wd),
        "v_local": v_local,
        "a_local": a_local,
        # the only force on the base is the arm's: m0 times its com acceleration (com = origin)
        "force": R.T @ (M0 * ab[:2]),
        "moment_z": np.array(I0 * wd),
    }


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
