"""An independent construction of the 4-4-...-4-5 spline for tests: per-segment linear solves.

Each segment's polynomial in real time is found by solving its boundary conditions as a small
linear system (Vandermonde-like), instead of the closed forms of docs/method.md that jerkplan uses.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def _row(t: float, degree: int, order: int) -> FloatArray:
    row = np.zeros(degree + 1)
    for k in range(order, degree + 1):
        factor = 1.0
        for step in range(order):
            factor *= k - step
        row[k] = factor * t ** (k - order)
    return row


def reference_coefficients(
    q0: FloatArray,
    v0: FloatArray,
    a0: FloatArray,
    qf: FloatArray,
    vf: FloatArray,
    af: FloatArray,
    q_knots: FloatArray,
    v_knots: FloatArray,
    durations: FloatArray,
) -> list[FloatArray]:
    """Real-time coefficients per segment, each of shape (n, degree + 1), lowest order first.

    Args:
        q0, v0, a0, qf, vf, af: shape (n,).
        q_knots, v_knots: shape (m, n).
        durations: shape (m + 1,).
    """
    m = q_knots.shape[0]
    qs = [q0, *q_knots, qf]
    vs = [v0, *v_knots, vf]
    a = a0.copy()
    out = []
    for i in range(m + 1):
        T = float(durations[i])
        if i < m:
            A = np.stack(
                [_row(0, 4, 0), _row(0, 4, 1), _row(0, 4, 2), _row(T, 4, 0), _row(T, 4, 1)]
            )
            rhs = np.stack([qs[i], vs[i], a, qs[i + 1], vs[i + 1]])
        else:
            A = np.stack(
                [
                    _row(0, 5, 0),
                    _row(0, 5, 1),
                    _row(0, 5, 2),
                    _row(T, 5, 0),
                    _row(T, 5, 1),
                    _row(T, 5, 2),
                ]
            )
            rhs = np.stack([qs[i], vs[i], a, qf, vf, af])
        coefficients = np.linalg.solve(A, rhs).T  # (n, degree+1)
        out.append(coefficients)
        a = np.array([np.dot(_row(T, coefficients.shape[1] - 1, 2), c) for c in coefficients])
    return out


def reference_evaluate(
    coefficients: list[FloatArray],
    durations: FloatArray,
    times: FloatArray,
    segments: NDArray[np.int64],
    order: int,
) -> FloatArray:
    """Derivative ``order`` at real ``times`` on the given segments; shape (N, n)."""
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    out = np.empty((times.shape[0], coefficients[0].shape[0]))
    for index, (t, s) in enumerate(zip(times, segments, strict=True)):
        c = coefficients[int(s)]
        row = _row(float(t - starts[s]), c.shape[1] - 1, order)
        out[index] = c @ row
    return out
