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


def _without_nan(t: FloatArray, value: float) -> FloatArray:
    """``t`` with NaN replaced by ``value`` (``numpy.nan_to_num`` without its inf handling,
    which costs more than the rest for a few polynomials; times here are finite or NaN)."""
    return np.where(np.isnan(t), value, t)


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
            guess = _without_nan(t, 0.5)
            f = _polyval(c, guess)
            fp = _polyval(slope, guess)
            step = np.where(np.abs(fp) > 0.0, f / np.where(fp != 0.0, fp, 1.0), 0.0)
            t = np.where(np.abs(step) < 1e-3, t - step, t)
        t = np.where((t > 0.0) & (t < 1.0), t, np.nan)
        roots[rows, :d] = t
    return roots.reshape(*shape, max(K - 1, 0))


def signed_maxima(polynomials: FloatArray, sign: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Exact maximum over ``t`` in [0, 1] of ``sign * polynomial(t)``, and where, for a batch.

    Args:
        polynomials: shape (B, K), lowest order first (zero-padded ones are solved at their
            true degree, `unit_interval_roots`).
        sign: shape (B,), +1 (the maximum) or -1 (minus the minimum).

    Returns:
        the maxima (B,) and their normalised times (B,); candidates are both ends and the
        real roots in (0, 1) of the derivative.
    """
    f = sign[:, None] * polynomials
    roots = unit_interval_roots(_derivative(f))  # (B, K - 2)
    times = np.concatenate([np.zeros((f.shape[0], 1)), np.ones((f.shape[0], 1)), roots], axis=1)
    values = np.where(np.isnan(times), -np.inf, _polyval(f, _without_nan(times, 0.0)))
    best = np.argmax(values, axis=1)
    rows = np.arange(f.shape[0])
    return values[rows, best], times[rows, best]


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


_BATCH_ELEMENTS = 4096
"""Polynomials (P * S * n * orders) up to which all orders are solved in one batch; above
it, one order at a time (no padding: fewer operations, where their cost dominates)."""


def _order_extremes(
    derivatives: list[FloatArray], durations: FloatArray, orders: list[int]
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Extremes of the derivative orders given, solved together.

    Their polynomials are zero-padded to one length; a padded polynomial is solved at its
    true degree (`unit_interval_roots`) and Horner evaluates it to the same bits, so the
    result does not depend on which orders share a batch.

    Args:
        derivatives: ``Q^(k)`` for k = 0..max(orders) + 1, shapes (P, S, n, 6 - k).
        durations: segment durations, shape (S,).
        orders: the orders, increasing.

    Returns:
        minimum, maximum, argmin, argmax, each (len(orders), P, S, n).
    """
    K = derivatives[orders[0]].shape[-1]
    shape = (len(orders), *derivatives[0].shape[:-1])
    polys = np.zeros((*shape, K))
    slopes = np.zeros((*shape, K - 1))
    for slot, order in enumerate(orders):
        size = derivatives[order].shape[-1]
        polys[slot, ..., :size] = derivatives[order]
        slopes[slot, ..., : size - 1] = derivatives[order + 1]
    roots = unit_interval_roots(slopes)  # (R, P, S, n, K - 2)
    ends = np.broadcast_to(np.array([0.0, 1.0]), (*roots.shape[:-1], 2))
    times = np.concatenate([ends, roots], axis=-1)
    values = _polyval(polys, _without_nan(times, 0.0))
    power = -np.array(orders, dtype=np.float64)[:, None, None, None, None]
    values = values * durations[None, None, :, None, None] ** power
    valid = ~np.isnan(times)
    high = np.where(valid, values, -np.inf)
    low = np.where(valid, values, np.inf)
    i_max = np.argmax(high, axis=-1)[..., None]
    i_min = np.argmin(low, axis=-1)[..., None]
    return (
        np.take_along_axis(low, i_min, axis=-1)[..., 0],
        np.take_along_axis(high, i_max, axis=-1)[..., 0],
        np.take_along_axis(times, i_min, axis=-1)[..., 0],
        np.take_along_axis(times, i_max, axis=-1)[..., 0],
    )


def segment_extremes(
    spline: KnotSpline, X: FloatArray, orders: tuple[int, ...] = (0, 1, 2, 3)
) -> SegmentExtremes:
    """Exact extremes of position, velocity, acceleration and jerk of each trajectory.

    Small inputs solve every chosen order in one batch (numpy's per-call overhead is what
    costs there), large ones one order at a time (`_BATCH_ELEMENTS`); the same bits either
    way.

    Args:
        spline: the problem's spline.
        X: decision vectors, shape (P, D).
        orders: the orders to compute; the others are NaN.
    """
    c = spline.coefficients(np.atleast_2d(np.asarray(X, dtype=np.float64)))  # (P, S, n, 6)
    P, S, n, _ = c.shape
    out = np.full((4, P, EXTREME_ORDERS, S, n), np.nan)  # minimum, maximum, argmin, argmax
    chosen = sorted(set(orders) & set(range(EXTREME_ORDERS)))
    if chosen:
        derivatives = [c]  # Q^(k): (P, S, n, 6 - k)
        for _ in range(max(chosen) + 1):
            derivatives.append(_derivative(derivatives[-1]))
        batches = [chosen] if P * S * n * len(chosen) <= _BATCH_ELEMENTS else [[o] for o in chosen]
        for batch in batches:
            for slot, part in enumerate(_order_extremes(derivatives, spline.durations, batch)):
                out[slot][:, batch] = np.moveaxis(part, 0, 1)
    return SegmentExtremes(minimum=out[0], maximum=out[1], argmin=out[2], argmax=out[3])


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
