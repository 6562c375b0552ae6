"""Where a cutting-plane round puts its new rows: the times between a violated peak's brackets.

Shared by the jerk epigraph cuts (`jerkplan.bound.cutting_planes`) and the limit cuts
(`jerkplan.bound.limit_cuts`). Times are normalised within a segment, in [0, 1].
"""

from __future__ import annotations

import numpy as np

from jerkplan.problem.model import FloatArray

MAX_CUT_ROUNDS = 60
"""Cutting-plane rounds before giving up (convergence takes a handful in practice)."""

FILL_ROWS = 48
"""Most rows added in one round between the row times that bracket a violated extreme."""

TIME_RESOLUTION = 1e-12
"""A cut time this close (normalised) to a row time already held adds nothing; a violated
extreme this close to one is the LP's round-off, not a missing row."""


def new_times(known: FloatArray, times: FloatArray) -> FloatArray:
    """``times`` (sorted, unique) less those within `TIME_RESOLUTION` of ``known``.

    Args:
        known: shape (K,), the row times held.
        times: shape (T,), candidate times.

    Returns:
        shape (T',), T' <= T, sorted.
    """
    gap = np.abs(times[:, None] - known[None, :]).min(axis=1)
    return np.unique(times[gap > TIME_RESOLUTION])


def bracket_fill(known: FloatArray, peak: float, spacing: float) -> FloatArray:
    """New cut times around a violated peak: its bracket filled evenly, and the peak itself.

    An LP optimum over rows at times ``known`` puts the peak of the function it relaxes in
    the middle of the two row times that bracket the true optimum's peak, and overshoots by
    about ``|f''| gap^2 / 8`` (the gap between them): one row per round at the peak only
    halves the gap. So the bracket ``(a, b)`` of ``known`` around ``peak`` gets rows at
    ``spacing`` (the caller's, for an overshoot within tolerance), at most `FILL_ROWS` of
    them: then the gap shrinks by that factor per round.

    Args:
        known: shape (K,), the row times held (normalised, in [0, 1]).
        peak: the violated peak's time.
        spacing: the row spacing whose overshoot is within tolerance.

    Returns:
        the new times, sorted, none within `TIME_RESOLUTION` of ``known``.
    """
    below, above = known[known < peak], known[known > peak]
    a = float(below.max()) if below.size else 0.0
    b = float(above.min()) if above.size else 1.0
    count = int(np.clip(np.ceil((b - a) / max(spacing, 1e-300)) - 1, 0, FILL_ROWS))
    return new_times(known, np.append(np.linspace(a, b, count + 2)[1:-1], peak))
