"""The three jerk objectives of docs/method.md section 4, computed exactly from the polynomials."""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal, get_args

import numpy as np

from jerkplan.trajectory.spline import FloatArray, KnotSpline

ObjectiveKind = Literal["segment-peak-sum", "peak", "squared-integral"]

JERK_OBJECTIVES: tuple[str, ...] = get_args(ObjectiveKind)
"""The jerk objectives, the kinds the kinematic bound and the polish are for."""

OBJECTIVE_UNITS: dict[str, str] = {
    "segment-peak-sum": "rad/s^3",
    "peak": "rad/s^3",
    "squared-integral": "rad^2/s^5",
}


def segment_peak_jerk(jerk_polynomials: FloatArray) -> FloatArray:
    """Exact max over normalised t in [0, 1] of |jerk| per segment and joint.

    Jerk is at most quadratic in t, so the maximum is at an end or at the parabola's vertex.

    Args:
        jerk_polynomials: shape (..., 3), ``p0 + p1 t + p2 t^2``.

    Returns:
        shape (...,), the peak |jerk|.
    """
    p0, p1, p2 = jerk_polynomials[..., 0], jerk_polynomials[..., 1], jerk_polynomials[..., 2]
    peak = np.maximum(np.abs(p0), np.abs(p0 + p1 + p2))
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(p2 != 0.0, -p1 / (2.0 * p2), -1.0)
    inside = (vertex > 0.0) & (vertex < 1.0)
    at_vertex = np.abs(p0 + p1 * vertex + p2 * vertex**2)
    return np.where(inside, np.maximum(peak, at_vertex), peak)


def _segment_peak_sum(spline: KnotSpline, X: FloatArray) -> FloatArray:
    peaks = segment_peak_jerk(spline.jerk_polynomials(X))  # (P, S, n)
    return np.asarray(peaks.max(axis=2).sum(axis=1))


def _peak(spline: KnotSpline, X: FloatArray) -> FloatArray:
    peaks = segment_peak_jerk(spline.jerk_polynomials(X))
    return np.asarray(peaks.max(axis=(1, 2)))


def _squared_integral(spline: KnotSpline, X: FloatArray) -> FloatArray:
    p = spline.jerk_polynomials(X)  # (P, S, n, 3)
    p0, p1, p2 = p[..., 0], p[..., 1], p[..., 2]
    # integral over t in [0, 1] of (p0 + p1 t + p2 t^2)^2, times T for real time.
    unit = p0**2 + p0 * p1 + (p1**2 + 2.0 * p0 * p2) / 3.0 + p1 * p2 / 2.0 + p2**2 / 5.0
    return np.asarray((unit.sum(axis=2) * spline.durations[None, :]).sum(axis=1))


OBJECTIVES: dict[str, Callable[[KnotSpline, FloatArray], FloatArray]] = {
    "segment-peak-sum": _segment_peak_sum,
    "peak": _peak,
    "squared-integral": _squared_integral,
}


def objective_values(spline: KnotSpline, X: FloatArray, kind: str) -> FloatArray:
    """Exact objective of each decision vector.

    Args:
        spline: the problem's spline.
        X: shape (P, D).
        kind: one of `OBJECTIVES`.

    Returns:
        shape (P,), in `OBJECTIVE_UNITS[kind]`.
    """
    return OBJECTIVES[kind](spline, np.atleast_2d(np.asarray(X, dtype=np.float64)))
