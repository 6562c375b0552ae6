"""Jerk as an affine map of the knots, and the epigraph rows ``+-jerk_ij(t) <= s`` it gives.

The jerk of joint j on segment i is the polynomial ``p0 + p1 t + p2 t^2`` in normalised time
``t`` (quadratic on the quintic last segment, linear on the quartic ones), and its
coefficients are affine in the decision vector ``x`` (shape (D,)):
``p = x @ matrix[:, i, j] + offset[i, j]`` (`KnotSpline.jerk_polynomial_map`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jerkplan.problem.model import FloatArray
from jerkplan.trajectory.spline import KnotSpline


class JerkMap:
    """The jerk polynomials of a spline as ``x @ matrix + offset``.

    Attributes:
        matrix: shape (D, S, n, 3), rad/s^3 per unit of each knot parameter.
        offset: shape (S, n, 3), rad/s^3.
    """

    def __init__(self, spline: KnotSpline) -> None:
        matrix, offset = spline.jerk_polynomial_map()
        S, n = spline.n_segments, spline.n_joints
        self.matrix: FloatArray = matrix.reshape(spline.dimension, S, n, 3)
        self.offset: FloatArray = offset.reshape(S, n, 3)

    def epigraph_rows(
        self,
        segment: NDArray[np.int64],
        joint: NDArray[np.int64],
        t: FloatArray,
        n_s: int,
        unit: float = np.inf,
    ) -> tuple[FloatArray, FloatArray]:
        """Epigraph rows ``+-jerk_ij(t) <= s`` at B points, scaled to a largest entry of 1.

        Args:
            segment, joint, t: shape (B,), the segment, joint and normalised time of each.
            n_s: epigraph variables, S (one per segment) or 1 (one in all).
            unit: the largest divisor of a row (rad/s^3): a row is divided by its largest
                entry or by this, whichever is smaller, so that HiGHS's feasibility tolerance
                on it is at most 1e-10 ``unit`` of jerk.

        Returns:
            rows of shape (2B, D + n_s) over ``(x, s)`` and their right-hand sides (2B,):
            first the upper side of every point, then the lower side.
        """
        basis = np.stack([np.ones_like(t), t, t * t], axis=1)  # (B, 3)
        jerk = np.einsum("bk,dbk->bd", basis, self.matrix[:, segment, joint, :])  # (B, D)
        offset = np.einsum("bk,bk->b", basis, self.offset[segment, joint])
        s_col = np.zeros((t.size, n_s))
        s_col[np.arange(t.size), segment if n_s > 1 else 0] = -1.0
        rows = np.concatenate([np.hstack([jerk, s_col]), np.hstack([-jerk, s_col])])
        rhs = np.concatenate([-offset, offset])
        divisor = np.minimum(np.abs(rows).max(axis=1), unit)
        return rows / divisor[:, None], rhs / divisor
