"""Component-first batched 3-vector and 3x3 algebra for the vectorised dynamics.

Layout: a batch of 3-vectors has shape (3, B), a batch of 3x3 matrices (3, 3, B); constants
broadcast as (3, 1) and (3, 3, 1). Component-first keeps every elementwise operation on long
contiguous rows, which is what makes the batched dynamics fast in numpy.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def cross(a: Array, b: Array) -> Array:
    """a x b for shapes (3, ...) (broadcasting); returns (3, ...)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    np.multiply(a[1], b[2], out=out[0])
    out[0] -= a[2] * b[1]
    np.multiply(a[2], b[0], out=out[1])
    out[1] -= a[0] * b[2]
    np.multiply(a[0], b[1], out=out[2])
    out[2] -= a[1] * b[0]
    return out


def dot(a: Array, b: Array) -> Array:
    """a . b for shapes (3, ...); returns (...)."""
    return np.asarray(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


def matvec(R: Array, v: Array) -> Array:
    """R v for R (3, 3, ...) and v (3, ...); returns (3, ...)."""
    return np.asarray(R[:, 0] * v[0] + R[:, 1] * v[1] + R[:, 2] * v[2])


def matmul(A: Array, B: Array) -> Array:
    """A B for shapes (3, 3, ...); returns (3, 3, ...)."""
    return np.asarray(A[:, 0:1] * B[0:1] + A[:, 1:2] * B[1:2] + A[:, 2:3] * B[2:3])


def matmul_t(A: Array, B: Array) -> Array:
    """A B^T for shapes (3, 3, ...); returns (3, 3, ...)."""
    Bt = np.swapaxes(B, 0, 1)
    return matmul(A, Bt)


def sym_inverse(M: Array) -> Array:
    """Inverse of a batch of symmetric 3x3 matrices (3, 3, ...), by the adjugate."""
    a, b, c = M[0, 0], M[0, 1], M[0, 2]
    d, e = M[1, 1], M[1, 2]
    f = M[2, 2]
    A = d * f - e * e
    B = c * e - b * f
    C = b * e - c * d
    D = a * f - c * c
    E = b * c - a * e
    F = a * d - b * b
    det = a * A + b * B + c * C
    inv = np.stack((np.stack((A, B, C)), np.stack((B, D, E)), np.stack((C, E, F))))
    return np.asarray(inv / det)


def skew_sq_inertia(m: Array | float, c: Array) -> Array:
    """m (|c|^2 E - c c^T), the parallel-axis term, for c (3, ...); returns (3, 3, ...)."""
    cc = dot(c, c)
    out = -m * (c[:, None] * c[None, :])
    out[0, 0] += m * cc
    out[1, 1] += m * cc
    out[2, 2] += m * cc
    return np.asarray(out)


def exp_so3(w: Array) -> Array:
    """Rotation matrices exp([w]x) for rotation vectors w of shape (..., 3); returns (..., 3, 3).

    Rodrigues' formula with series expansions below 1e-4 rad (error < 1e-17).
    """
    th2 = np.einsum("...i,...i->...", w, w)
    th = np.sqrt(th2)
    small = th < 1e-4
    ths = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th2 / 6.0, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th2 / 24.0, (1.0 - np.cos(ths)) / (ths * ths))
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    zero = np.zeros_like(x)
    K = np.stack(
        (np.stack((zero, -z, y), -1), np.stack((z, zero, -x), -1), np.stack((-y, x, zero), -1)),
        -2,
    )
    K2 = K @ K
    eye = np.eye(3)
    return np.asarray(eye + a[..., None, None] * K + b[..., None, None] * K2)


def rotation_angle(R: Array) -> Array:
    """Angle in rad (0..pi) of rotation matrices R (..., 3, 3); returns (...).

    atan2 of the sine (from the skew part) and cosine (from the trace), accurate at small angles.
    """
    tr = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    sx = R[..., 2, 1] - R[..., 1, 2]
    sy = R[..., 0, 2] - R[..., 2, 0]
    sz = R[..., 1, 0] - R[..., 0, 1]
    s = 0.5 * np.sqrt(sx * sx + sy * sy + sz * sz)
    return np.asarray(np.arctan2(s, 0.5 * (tr - 1.0)))
