"""The durations at a total T when via-points pin their knots' times (docs/method.md 8.5).

A via (joint or Cartesian) sits at an inter-knot of the nominal durations (the largest
total, split as given: `jerkplan.problem.vias` resolves it there) and pins that knot's time
at every total the outer search tries: the sum of the durations before it stays the via's
time. With vias at inter-knots k_1 < ... < k_r, every segment before k_r keeps its nominal
duration (each section between two vias is pinned at both ends, and split as given within),
and the segments after k_r share T - t_r in the split's proportions. The durations are then
affine in T, ``d(T) = offset + T slope``; without vias, ``d(T) = T fractions`` as before.
Time scaling does not apply (the pinned segments do not scale), so the outer search solves
at each total it tries.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jerkplan.problem.free_durations import FreeDurations
from jerkplan.problem.model import FloatArray, Problem


def last_via_knot(problem: Problem) -> int | None:
    """The latest inter-knot (1..m) a via pins, or None without vias."""
    knots = [knot for knot, _ in problem.via_poses]
    if problem.knot_q is not None:
        fixed = np.flatnonzero(~np.isnan(problem.knot_q).all(axis=1))
        knots += [int(k) + 1 for k in fixed]
    return max(knots) if knots else None


@dataclass(frozen=True)
class DurationMap:
    """Segment durations (m+1,) as a function of the total T, s.

    Attributes:
        fractions: the split, shape (m+1,).
        offset, slope: ``d(T) = offset + T slope`` when vias pin knots, else None
            (``d(T) = T fractions``).
        smallest: s, the smallest total allowed (the free total's ``min``, or with vias the
            last via's time plus ``min_segment`` for each segment after it, if larger).
    """

    fractions: FloatArray
    offset: FloatArray | None = None
    slope: FloatArray | None = None
    smallest: float = 0.0

    @property
    def pinned(self) -> bool:
        """Whether vias pin knot times (then time scaling does not apply)."""
        return self.offset is not None

    def __call__(self, total: float) -> FloatArray:
        """The durations at total ``total`` (s), shape (m+1,)."""
        if self.offset is None or self.slope is None:
            return np.asarray(total * self.fractions, dtype=np.float64)
        return np.asarray(self.offset + total * self.slope, dtype=np.float64)


def duration_map(problem: Problem, free: FreeDurations, fractions: FloatArray) -> DurationMap:
    """The durations of ``problem`` at a total, split by ``fractions`` (m+1,) and pinned at
    its vias (module docstring); ``problem.spline.durations`` are the nominal ones."""
    fractions = np.asarray(fractions, dtype=np.float64)
    knot = last_via_knot(problem)
    if knot is None:
        return DurationMap(fractions, smallest=free.total_min)
    nominal = np.asarray(problem.spline.durations, dtype=np.float64)
    pinned_time = float(nominal[:knot].sum())
    tail = fractions[knot:] / fractions[knot:].sum()
    offset = np.concatenate([nominal[:knot], -pinned_time * tail])
    slope = np.concatenate([np.zeros(knot), tail])
    tail_segments = fractions.size - knot
    smallest = max(free.total_min, pinned_time + tail_segments * free.min_segment)
    return DurationMap(fractions, offset, slope, smallest)
