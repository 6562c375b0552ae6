"""Exact extremes of the spline's polynomials over each segment, vectorised over trajectories.

On segment ``i`` the derivative of order ``r`` (0 = position .. 3 = jerk) is the polynomial
``Q_i^(r)(t) / T_i^r`` in normalised time ``t`` in [0, 1] (docs/method.md section 2). Its
extremes over the closed segment are among ``t = 0``, ``t = 1`` and the real roots in (0, 1)
of its derivative ``Q_i^(r+1)``, a polynomial of degree at most ``4 - r``. The roots are the
eigenvalues of companion matrices, one batched ``numpy.linalg.eigvals`` call per degree
(a polynomial whose leading coefficients vanish is solved at its true degree), refined by two
Newton steps; no Python loop runs over trajectories, segments or joints.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jerkplan.trajectory.spline import N_COEFFICIENTS, FloatArray, KnotSpline

EXTREME_ORDERS = 4
"""Orders whose extremes are computed: position, velocity, acceleration, jerk."""

_MAX_ROOTS = N_COEFFICIENTS - 2
"""Largest degree of a derivative's derivative: 4 (position of the quintic)."""

_IMAG_TOLERANCE = 1e-7
"""An eigenvalue with |imag| below this (times 1 + |real|) is a real root."""

_DEGREE_TOLERANCE = 1e-13
"""A leading coefficient below this times the largest one is treated as zero."""


def _derivative(coefficients: FloatArray) -> FloatArray:
    """Coefficients (lowest first) of d/dt of polynomials (..., K); shape (..., K - 1)."""
    k = np.arange(1, coefficients.shape[-1])
    return np.asarray(coefficients[..., 1:] * k)


def _polyval(coefficients: FloatArray, t: FloatArray) -> FloatArray:
    """Horner: polynomials (..., K) at times (..., R), shape (..., R)."""
    value = np.zeros(np.broadcast_shapes((*coefficients.shape[:-1], 1), t.shape))
    for k in range(coefficients.shape[-1] - 1, -1, -1):
        value = value * t + coefficients[..., k : k + 1]
    return value


def _low_degree_roots(c: FloatArray) -> FloatArray:
    """Real roots in (0, 1) of linear or quadratic polynomials c (B, 2 or 3), NaN elsewhere;
    the quadratic by the cancellation-free form q = -(b + sign(b) sqrt(disc)) / 2."""
    if c.shape[1] == 2:
        t = -c[:, 0] / c[:, 1]
        return np.where((t > 0.0) & (t < 1.0), t, np.nan)[:, None]
    a, b, c0 = c[:, 2], c[:, 1], c[:, 0]
    disc = b * b - 4.0 * a * c0
    real = disc >= 0.0
    q = -0.5 * (b + np.where(b >= 0.0, 1.0, -1.0) * np.sqrt(np.where(real, disc, 0.0)))
    with np.errstate(divide="ignore", invalid="ignore"):
        both = np.stack([q / a, np.where(q != 0.0, c0 / q, np.nan)], axis=1)
    both = np.where(real[:, None] & (both > 0.0) & (both < 1.0), both, np.nan)
    return np.asarray(both)


def unit_interval_roots(coefficients: FloatArray) -> FloatArray:
    """Real roots in (0, 1) of polynomials given lowest order first.

    Args:
        coefficients: shape (..., K), K <= 6.

    Returns:
        shape (..., K - 1): the roots, NaN in unused slots.
    """
    shape = coefficients.shape[:-1]
    K = coefficients.shape[-1]
    flat = coefficients.reshape(-1, K)
    roots = np.full((flat.shape[0], max(K - 1, 0)), np.nan)
    magnitude = np.abs(flat).max(axis=1, initial=0.0)
    significant = np.abs(flat) > _DEGREE_TOLERANCE * magnitude[:, None]
    degree = np.where(significant.any(axis=1), K - 1 - np.argmax(significant[:, ::-1], axis=1), 0)
    for d in range(1, K):
        rows = np.flatnonzero(degree == d)
        if rows.size == 0:
            continue
        c = flat[rows, : d + 1]
        if d <= 2:
            roots[rows, :d] = _low_degree_roots(c)
            continue
        monic = c[:, :d] / c[:, d : d + 1]  # (B, d)
        companion = np.zeros((rows.size, d, d))
        companion[:, 0, :] = -monic[:, ::-1]
        if d > 1:
            companion[:, np.arange(1, d), np.arange(d - 1)] = 1.0
        eig = np.linalg.eigvals(companion)
        real = np.abs(eig.imag) <= _IMAG_TOLERANCE * (1.0 + np.abs(eig.real))
        t = np.where(real, eig.real, np.nan)
        slope = _derivative(c)
        for _ in range(2):  # Newton on the root itself: the eigenvalues are good to ~1e-8
            f = _polyval(c, np.nan_to_num(t, nan=0.5))
            fp = _polyval(slope, np.nan_to_num(t, nan=0.5))
            step = np.where(np.abs(fp) > 0.0, f / np.where(fp != 0.0, fp, 1.0), 0.0)
            t = np.where(np.abs(step) < 1e-3, t - step, t)
        t = np.where((t > 0.0) & (t < 1.0), t, np.nan)
        roots[rows, :d] = t
    return roots.reshape(*shape, max(K - 1, 0))


@dataclass(frozen=True)
class SegmentExtremes:
    """Exact extremes of orders 0..3 of P trajectories, per segment and joint.

    Attributes:
        minimum, maximum: shape (P, 4, S, n), in rad/s^order, over each closed segment.
        argmin, argmax: shape (P, 4, S, n), normalised time in [0, 1] where they occur.
    """

    minimum: FloatArray
    maximum: FloatArray
    argmin: FloatArray
    argmax: FloatArray


def segment_extremes(
    spline: KnotSpline, X: FloatArray, orders: tuple[int, ...] = (0, 1, 2, 3)
) -> SegmentExtremes:
    """Exact extremes of position, velocity, acceleration and jerk of each trajectory.

    Args:
        spline: the problem's spline.
        X: decision vectors, shape (P, D).
        orders: the orders to compute; the others are NaN.
    """
    c = spline.coefficients(np.atleast_2d(np.asarray(X, dtype=np.float64)))  # (P, S, n, 6)
    P, S, n, _ = c.shape
    minimum = np.full((P, EXTREME_ORDERS, S, n), np.nan)
    maximum = minimum.copy()
    argmin = minimum.copy()
    argmax = minimum.copy()
    poly = c
    for order in range(EXTREME_ORDERS):
        slope = _derivative(poly)  # degree 4 - order
        if order not in orders:
            poly = slope
            continue
        roots = unit_interval_roots(slope)  # (P, S, n, 5 - order - 1)
        ends = np.broadcast_to(np.array([0.0, 1.0]), (P, S, n, 2))
        times = np.concatenate([ends, roots], axis=-1)
        values = _polyval(poly, np.nan_to_num(times, nan=0.0))
        scale = spline.durations[None, :, None, None] ** -order
        values = values * scale
        valid = ~np.isnan(times)
        high = np.where(valid, values, -np.inf)
        low = np.where(valid, values, np.inf)
        i_max = np.argmax(high, axis=-1)[..., None]
        i_min = np.argmin(low, axis=-1)[..., None]
        maximum[:, order] = np.take_along_axis(high, i_max, axis=-1)[..., 0]
        minimum[:, order] = np.take_along_axis(low, i_min, axis=-1)[..., 0]
        argmax[:, order] = np.take_along_axis(times, i_max, axis=-1)[..., 0]
        argmin[:, order] = np.take_along_axis(times, i_min, axis=-1)[..., 0]
        poly = slope
    return SegmentExtremes(minimum=minimum, maximum=maximum, argmin=argmin, argmax=argmax)


def sampled_bounds(
    spline: KnotSpline, X: FloatArray, samples: FloatArray, order: int
) -> tuple[FloatArray, FloatArray]:
    """Rigorous bounds on derivative ``order`` over each segment from its samples alone.

    Between samples ``Delta`` apart (normalised time), linear interpolation misses a function
    by at most ``max |f''| Delta^2 / 8``; here ``f'' = Q^(order+2)(t) / T^order`` is a
    polynomial in ``t`` in [0, 1], so ``max |f''| <= sum_k |coefficient_k|``. No root is
    found: a cheap test of whether a segment can come near a bound at all.

    Args:
        spline: the problem's spline.
        X: decision vectors, shape (P, D).
        samples: shape (P, 4, S, Ns, n), ``spline.samples(X)``.
        order: 0 = position .. 3 = jerk.

    Returns:
        ``(low, high)``, each (P, S, n): below the segment's minimum and above its maximum.
    """
    c = spline.coefficients(np.atleast_2d(np.asarray(X, dtype=np.float64)))  # (P, S, n, 6)
    for _ in range(order + 2):
        c = _derivative(c)
    curvature = np.abs(c).sum(axis=-1) * spline.durations[None, :, None] ** -order  # (P, S, n)
    delta = float(np.diff(spline.normalised_grid).max())
    slack = curvature * delta * delta / 8.0
    values = samples[:, order]  # (P, S, Ns, n)
    return values.min(axis=2) - slack, values.max(axis=2) + slack


@dataclass(frozen=True)
class Extremes:
    """Exact minima and maxima of one trajectory.

    Attributes:
        minimum, maximum: shape (3, m+1, n): orders 0..2 (rad, rad/s, rad/s^2) per segment
            and joint, over the whole closed segment.
    """

    minimum: FloatArray
    maximum: FloatArray

    def overall(self) -> tuple[FloatArray, FloatArray]:
        """Minimum and maximum over all segments, each of shape (3, n)."""
        return self.minimum.min(axis=1), self.maximum.max(axis=1)


def trajectory_extremes(spline: KnotSpline, x: FloatArray) -> Extremes:
    """Extremes of q, qd, qdd of one trajectory from each polynomial's critical points and ends.

    Args:
        spline: the problem's spline.
        x: one decision vector, shape (D,).
    """
    extremes = segment_extremes(spline, np.asarray(x)[None, :])
    return Extremes(minimum=extremes.minimum[0, :3], maximum=extremes.maximum[0, :3])
