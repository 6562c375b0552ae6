"""Base attitude from body angular velocities: per-step exp map plus a log-depth scan.

Per step, Omega = dt (w0 + w1) / 2 (trapezoidal, global order 2) or, when the angular
accelerations are known, the Hermite-Magnus step
Omega = dt (w0 + w1) / 2 + dt^2 (w0' - w1') / 12 + dt^2 (w0 x w1) / 12 (global order 4).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jerkplan.robot.vec3 import exp_so3, rotation_angle

Array = NDArray[np.float64]


def prefix_products(E: Array) -> Array:
    """Inclusive prefix products E_0 E_1 ... E_j along axis -3 of E (..., N, 3, 3).

    Hillis-Steele doubling: ceil(log2 N) batched matmuls, no Python loop over N.
    """
    X = np.array(E, copy=True)
    N = X.shape[-3]
    d = 1
    while d < N:
        X[..., d:, :, :] = X[..., :-d, :, :] @ X[..., d:, :, :]
        d *= 2
    return X


def step_vectors(times: Array, w: Array, wd: Array | None = None) -> Array:
    """Per-step rotation vectors Omega_i (..., N-1, 3) with R_{i+1} = R_i exp([Omega_i]x).

    ``w`` (..., N, 3) is the body (LOCAL) angular velocity in rad/s at ``times`` (N,), ``wd``
    its time derivative (rad/s^2) or None. Trapezoidal (local error O(dt^3)) without ``wd``,
    fourth-order Hermite-Magnus (local error O(dt^5)) with it.
    """
    dt = np.diff(times)[:, None]
    w0, w1 = w[..., :-1, :], w[..., 1:, :]
    omega = 0.5 * (w0 + w1) * dt
    if wd is not None:
        h2 = dt * dt / 12.0
        omega = omega + h2 * (wd[..., :-1, :] - wd[..., 1:, :]) + h2 * np.cross(w0, w1)
    return np.asarray(omega)


def step_rotations(times: Array, w: Array, wd: Array | None = None) -> Array:
    """Per-step rotations exp([Omega_i]x), shape (..., N-1, 3, 3); see ``step_vectors``."""
    return exp_so3(step_vectors(times, w, wd))


def attitude_rotations(times: Array, w: Array, wd: Array | None = None) -> Array:
    """Base rotations R(t_i) relative to R(t_0), shape (..., N, 3, 3), from w (..., N, 3) and
    optionally its derivative wd (..., N, 3)."""
    steps = prefix_products(step_rotations(times, w, wd))
    eye = np.broadcast_to(np.eye(3), (*w.shape[:-2], 1, 3, 3))
    return np.concatenate([eye, steps], axis=-3)


def attitude_angles(times: Array, w: Array, wd: Array | None = None) -> Array:
    """Angle (rad) of R(t_i) relative to R(t_0), shape (..., N), from w (..., N, 3) and
    optionally its derivative wd (..., N, 3) (fourth order instead of second)."""
    return rotation_angle(attitude_rotations(times, w, wd))
