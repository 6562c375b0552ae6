"""Exact extremes of position, velocity and acceleration per segment, for the final report."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as npoly

from jerkplan.trajectory.spline import FloatArray, KnotSpline

_ROOT_IMAG_TOLERANCE = 1e-9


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


def _critical_points(coefficients: FloatArray) -> FloatArray:
    """Real roots in (0, 1) of the derivative of a polynomial given lowest order first."""
    derivative = npoly.polyder(coefficients)
    derivative = np.trim_zeros(derivative, "b")
    if derivative.size <= 1:
        return np.empty(0)
    roots = npoly.polyroots(derivative)
    real = roots.real[np.abs(roots.imag) <= _ROOT_IMAG_TOLERANCE * (1.0 + np.abs(roots.real))]
    return real[(real > 0.0) & (real < 1.0)]


def trajectory_extremes(spline: KnotSpline, x: FloatArray) -> Extremes:
    """Extremes from each polynomial's critical points and the segment ends.

    Args:
        spline: the problem's spline.
        x: one decision vector, shape (D,).
    """
    coefficients = spline.coefficients(np.asarray(x)[None, :])[0]  # (S, n, 6)
    n_segments, n_joints, _ = coefficients.shape
    minimum = np.empty((3, n_segments, n_joints))
    maximum = np.empty((3, n_segments, n_joints))
    for order in range(3):
        for segment in range(n_segments):
            scale = spline.durations[segment] ** -order
            for joint in range(n_joints):
                poly = coefficients[segment, joint]
                for _ in range(order):
                    poly = npoly.polyder(poly)
                candidates = np.concatenate([[0.0, 1.0], _critical_points(poly)])
                values = npoly.polyval(candidates, poly) * scale
                minimum[order, segment, joint] = values.min()
                maximum[order, segment, joint] = values.max()
    return Extremes(minimum=minimum, maximum=maximum)
