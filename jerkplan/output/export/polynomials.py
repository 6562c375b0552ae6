"""The trajectory of a result as exact piecewise polynomials in physical time.

A result.json holds everything the spline needs: the boundary states and the segment
durations (``config.task``) and the inter-knot positions and velocities (``knots``). From them
`Polynomials.of` rebuilds the 4-4-...-4-5 spline exactly (the same affine map the solver
used, `jerkplan.trajectory.spline.KnotSpline`) and writes each segment's polynomial in the
time since the segment's start, the form a controller or MATLAB reads without knowing the
spline.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.output.result_schema import ResultFile
from jerkplan.trajectory.spline import N_COEFFICIENTS, BoundaryState, KnotSpline

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Polynomials:
    """Joint positions as piecewise polynomials of degree at most 5.

    Attributes:
        joint_names: the n joints, in the result's order.
        knot_times: shape (S + 1,), seconds, the segment boundaries from 0 to the total.
        coefficients: shape (S, n, 6): on segment ``s``, joint ``j`` is at
            ``sum_k coefficients[s, j, k] * (t - knot_times[s]) ** k`` rad (k = 0..5, in
            rad / s^k).
    """

    joint_names: tuple[str, ...]
    knot_times: FloatArray
    coefficients: FloatArray

    @classmethod
    def of(cls, document: ResultFile) -> Polynomials:
        """The exact polynomials of a validated result.json."""
        task = document.config.task

        def state(which: str) -> BoundaryState:
            block = getattr(task, which)
            return BoundaryState(*(np.asarray(getattr(block, k), dtype=np.float64) for k in "qva"))

        durations = np.asarray(task.durations, dtype=np.float64)
        knots = document.knots
        goal = state("goal")
        if knots.goal_q is not None:  # an end-effector goal: the final positions solved for
            goal = BoundaryState(np.asarray(knots.goal_q, dtype=np.float64), goal.v, goal.a)
        spline = KnotSpline(state("start"), goal, durations, samples_per_segment=2)
        x = np.concatenate([np.ravel(knots.q), np.ravel(knots.v)]).astype(np.float64)
        normalised = spline.coefficients(x[None, :])[0]  # (S, n, 6), in t / T_s
        powers = durations[:, None, None] ** -np.arange(N_COEFFICIENTS, dtype=np.float64)
        return cls(tuple(document.robot.joint_names), spline.knot_times, normalised * powers)

    @property
    def duration(self) -> float:
        """The motion's total time, s."""
        return float(self.knot_times[-1])

    def evaluate(
        self, times: FloatArray, order: int = 0, segments: NDArray[np.intp] | None = None
    ) -> FloatArray:
        """Derivative ``order`` (0..5) at ``times`` (N,) s in [0, duration]: (N, n) rad/s^order.

        segments: (N,), the segment of each time (the CSV's ``segment`` column; the jerk is
        discontinuous at a knot); by default a knot time belongs to the later segment.
        """
        times = np.asarray(times, dtype=np.float64)
        if segments is None:
            last = self.coefficients.shape[0] - 1
            found = np.searchsorted(self.knot_times, times, side="right") - 1
            segments = np.clip(found, 0, last)
        tau = (times - self.knot_times[segments])[:, None]
        return horner(self.coefficients[segments], tau, order)


def horner(coefficients: FloatArray, tau: FloatArray, order: int) -> FloatArray:
    """Derivative ``order`` of polynomials in ascending powers, at ``tau``.

    coefficients: (..., K); tau: broadcastable to ``coefficients.shape[:-1]``, each
    polynomial's argument. Returns ``coefficients.shape[:-1]``.
    """
    K = coefficients.shape[-1]
    result = np.zeros(coefficients.shape[:-1])
    for k in range(K - 1, order - 1, -1):  # K - order steps, never over samples
        falling = float(np.prod(np.arange(k - order + 1, k + 1)))
        result = result * tau + falling * coefficients[..., k]
    return result
