"""Base attitude from body angular velocities: trapezoidal exp map plus a log-depth scan."""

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


def step_rotations(times: Array, w: Array) -> Array:
    """Per-step rotations exp(dt (w_i + w_{i+1}) / 2), shape (..., N-1, 3, 3).

    ``w`` (..., N, 3) is the body (LOCAL) angular velocity in rad/s at ``times`` (N,), so that
    R_{i+1} = R_i exp(...). Local error O(dt^3), global order 2.
    """
    dt = np.diff(times)
    omega = 0.5 * (w[..., 1:, :] + w[..., :-1, :]) * dt[:, None]
    return exp_so3(omega)


def attitude_rotations(times: Array, w: Array) -> Array:
    """Base rotations R(t_i) relative to R(t_0), shape (..., N, 3, 3), from w (..., N, 3)."""
    steps = prefix_products(step_rotations(times, w))
    eye = np.broadcast_to(np.eye(3), (*w.shape[:-2], 1, 3, 3))
    return np.concatenate([eye, steps], axis=-3)


def attitude_angles(times: Array, w: Array) -> Array:
    """Angle (rad) of R(t_i) relative to R(t_0), shape (..., N), from w (..., N, 3)."""
    return rotation_angle(attitude_rotations(times, w))
