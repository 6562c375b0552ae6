"""Free-floating manipulability: which task rows an arm can span, and w = sqrt(det(J J^T))."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

ROW_NAMES = ("x", "y", "z", "wx", "wy", "wz")


def choose_task_rows(
    jacobian: Callable[[Array], Array],
    q_lower: Array,
    q_upper: Array,
    seed: int = 20060401,
) -> tuple[int, ...]:
    """Rows of the 6-row generalised Jacobian that the arm spans, chosen once per robot.

    Args:
        jacobian: q (n,) -> the generalised Jacobian (6, n), [linear; angular] rows.
        q_lower, q_upper: shape (n,), position limits, +-inf where none.

    Rule: at one seeded random configuration (uniform within the finite position limits,
    [-pi, pi] elsewhere), walk the rows in the order x, y, z, wx, wy, wz and keep a row when
    it raises the rank of the kept rows (SVD, relative tolerance 1e-9), stopping at n rows.
    Positions come first, so a planar 2-joint arm gets (x, y) and a 6-joint arm all six.
    """
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(q_lower), q_lower, -np.pi)
    hi = np.where(np.isfinite(q_upper), q_upper, np.pi)
    q = rng.uniform(lo, hi)
    Jg = jacobian(q)
    tol = 1e-9 * max(1.0, float(np.abs(Jg).max()))
    rows: list[int] = []
    for r in range(6):
        if len(rows) == q.shape[0]:
            break
        if np.linalg.matrix_rank(Jg[[*rows, r]], tol=tol) > len(rows):
            rows.append(r)
    return tuple(rows)


def manipulability(Jg: Array, rows: tuple[int, ...]) -> Array:
    """w = sqrt(det(J J^T)) of J = Jg[..., rows, :] for Jg of shape (..., 6, n); returns (...)."""
    if not rows:
        return np.zeros(Jg.shape[:-2])
    J = Jg[..., list(rows), :]
    det = np.linalg.det(J @ np.swapaxes(J, -1, -2))
    return np.asarray(np.sqrt(np.maximum(det, 0.0)))
