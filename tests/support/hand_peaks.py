"""The hand-derived planar model of `tests.support.robot_helpers` vectorised over points, and
the peaks of its torques and base loads sampled far finer than any grid."""

from __future__ import annotations

import numpy as np

from jerkplan.problem.model import FloatArray, Problem
from tests.support.robot_helpers import INERTIAS, MASSES

DENSE = 5000
"""Reference points per segment."""


def _batch_jacobians(Q: FloatArray) -> tuple[list[FloatArray], list[FloatArray]]:
    """Centre-of-mass Jacobians (B, 2, 5) and angle rows (5,) of the hand model at Q (B, 5)."""
    B = Q.shape[0]
    th, p1 = Q[:, 2], Q[:, 2] + Q[:, 3]
    p2 = p1 + Q[:, 4]
    du1 = np.stack([-np.sin(p1), np.cos(p1)], axis=1)
    du2 = np.stack([-np.sin(p2), np.cos(p2)], axis=1)
    dth = np.stack([-0.5 * np.sin(th), 0.5 * np.cos(th)], axis=1)
    J0 = np.zeros((B, 2, 5), dtype=Q.dtype)
    J0[:, :, 0:2] = np.eye(2)
    J1, J2 = J0.copy(), J0.copy()
    J1[:, :, 2] = dth + 0.5 * du1
    J1[:, :, 3] = 0.5 * du1
    J2[:, :, 2] = dth + du1 + 0.5 * du2
    J2[:, :, 3] = du1 + 0.5 * du2
    J2[:, :, 4] = 0.5 * du2
    W = [np.array([0, 0, 1, 0, 0.0]), np.array([0, 0, 1, 1, 0.0]), np.array([0, 0, 1, 1, 1.0])]
    return [J0, J1, J2], W


def _batch_mass(Q: FloatArray) -> FloatArray:
    Jc, W = _batch_jacobians(Q)
    M = np.zeros((Q.shape[0], 5, 5), dtype=Q.dtype)
    for m, inertia, J, w in zip(MASSES, INERTIAS, Jc, W, strict=True):
        M = M + m * np.einsum("bik,bil->bkl", J, J) + inertia * np.outer(w, w)
    return M


def hand_dynamics(q: FloatArray, qd: FloatArray, qdd: FloatArray) -> dict[str, FloatArray]:
    """Torques (B, 2), base force norm (B,) and moment norm (B,) of the hand model, base at
    the origin with angle 0 (zero gravity: none of them depends on the base pose)."""
    B = q.shape[0]
    Q = np.concatenate([np.zeros((B, 3)), q], axis=1)
    M = _batch_mass(Q)
    dM = np.empty((B, 5, 5, 5))
    for k in range(5):  # complex step, as the original
        Qc = Q.astype(complex)
        Qc[:, k] += 1e-30j
        dM[..., k] = _batch_mass(Qc).imag / 1e-30
    Mb, Mbm = M[:, :3, :3], M[:, :3, 3:]
    vb = -np.linalg.solve(Mb, np.einsum("bij,bj->bi", Mbm, qd)[..., None])[..., 0]
    Qd = np.concatenate([vb, qd], axis=1)
    Mdot = np.einsum("bijk,bk->bij", dM, Qd)
    c = np.einsum("bij,bj->bi", Mdot, Qd) - 0.5 * np.einsum("bi,bijk,bj->bk", Qd, dM, Qd)
    rhs = np.einsum("bij,bj->bi", Mbm, qdd) + c[:, :3]
    ab = -np.linalg.solve(Mb, rhs[..., None])[..., 0]
    tau = np.einsum("bji,bj->bi", Mbm, ab) + np.einsum("bij,bj->bi", M[:, 3:, 3:], qdd) + c[:, 3:]
    return {
        "tau": tau,
        "base_force": np.linalg.norm(MASSES[0] * ab[:, :2], axis=1),
        "base_moment": np.abs(INERTIAS[0] * ab[:, 2]),
    }


def dense_peaks(problem: Problem, x: FloatArray) -> dict[str, FloatArray]:
    """Largest ``sign * value`` per side of tau (4: upper j1, j2, then -lower) and of the base
    norms, over DENSE points per segment of the hand model."""
    spline = problem.spline
    inside = np.linspace(1e-12, 1 - 1e-12, DENSE)
    times = np.concatenate(
        [spline.knot_times[i] + spline.durations[i] * inside for i in range(spline.n_segments)]
    )
    q, qd, qdd = (spline.evaluate(x, times, order) for order in range(3))
    dyn = hand_dynamics(q, qd, qdd)
    tau = dyn["tau"]
    return {
        "tau": np.concatenate([tau.max(axis=0), (-tau).max(axis=0)]),
        "base_force": np.array([dyn["base_force"].max()]),
        "base_moment": np.array([dyn["base_moment"].max()]),
    }
