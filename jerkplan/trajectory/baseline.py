"""The non-optimised reference trajectory that every result is compared with."""

from __future__ import annotations

import numpy as np

from jerkplan.trajectory.spline import FloatArray, KnotSpline

BASELINE_DESCRIPTION = (
    "inter-knots on the straight line from start to goal at the knot times, "
    "each knot velocity the mean velocity (goal - start) / total duration"
)


def baseline_knots(spline: KnotSpline) -> FloatArray:
    """The baseline decision vector, shape (D,).

    With a free goal (`KnotSpline.free_goal`), the goal's default positions end it.

    Knot positions are spaced between start and goal in proportion to the knot times (evenly
    for equal durations); every knot velocity is the mean velocity of the whole motion.
    """
    times = spline.knot_times
    total = times[-1]
    fraction = times[1:-1] / total  # (m,)
    q0, qf = spline.start.q, spline.goal.q
    positions = q0[None, :] + fraction[:, None] * (qf - q0)[None, :]
    velocities = np.broadcast_to((qf - q0) / total, positions.shape)
    goal = [qf] if spline.free_goal else []  # a free goal's default final positions
    return np.concatenate([positions.ravel(), velocities.ravel(), *goal])
