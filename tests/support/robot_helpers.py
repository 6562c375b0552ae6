"""Shared givens for the robot tests: robots on spacecraft, smooth polynomial motions, and a
hand-derived Lagrangian model of the planar 2-DOF space robot.

The Lagrangian reference uses numpy only: generalised coordinates Q = (x, y, theta, q1, q2) of
the 40 kg base and the two links (docs/method.md section 9), the mass matrix from the kinetic energy
of the three bodies, the Coriolis/centrifugal vector from the exact derivative of the mass matrix
(complex-step differentiation, exact to rounding), and the zero-momentum solve.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from jerkplan.robot.examples import LOCKED, example_urdf
from jerkplan.robot.loading import load_urdf
from jerkplan.robot.model import Robot
from jerkplan.robot.spec import BaseKind, SpacecraftSpec

Array = NDArray[np.float64]
PLANAR_URDF = Path(__file__).resolve().parents[2] / "robots" / "planar2dof.urdf"
SPACECRAFT = SpacecraftSpec(300.0, np.diag([60.0, 70.0, 50.0]), np.array([0.05, -0.1, -0.6]))


def robot(name: str, base: BaseKind = "free-flyer", mass: float | None = None) -> Robot:
    """``planar`` (the bundled URDF, no extra body) or an example on a 300 kg spacecraft
    (with the example's locked joints welded, as a problem file naming it gets)."""
    if name == "planar":
        return load_urdf(PLANAR_URDF, base=base)
    sc = SPACECRAFT
    if mass is not None:
        sc = SpacecraftSpec(mass, mass * np.eye(3), SPACECRAFT.com)
    path = example_urdf(name)
    assert path is not None
    return load_urdf(path, base=base, spacecraft=sc, locked=LOCKED.get(name))


def polynomial_motion(
    n: int, times: Array, seed: int = 0, scale: float = 1.0
) -> tuple[Array, Array, Array]:
    """A random quintic joint motion q(t) and its derivatives, each shape (len(times), n)."""
    rng = np.random.default_rng(seed)
    T = float(times[-1]) if times[-1] > 0 else 1.0
    c = rng.normal(size=(6, n)) * scale / T ** np.arange(6)[:, None]
    t = times[:, None]
    q = sum(c[k] * t**k for k in range(6))
    qd = sum(k * c[k] * t ** (k - 1) for k in range(1, 6))
    qdd = sum(k * (k - 1) * c[k] * t ** (k - 2) for k in range(2, 6))
    return np.asarray(q), np.asarray(qd), np.asarray(qdd)


def random_states(n: int, count: int, seed: int = 1) -> tuple[Array, Array, Array]:
    """Random states (q in [-pi, pi], qd, qdd standard normal), each shape (count, n)."""
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-np.pi, np.pi, (count, n)),
        rng.normal(size=(count, n)),
        rng.normal(size=(count, n)),
    )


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
