"""The continuous-time maxima of one dynamic limit, per sample interval (a plain record)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class IntervalPeaks:
    """Maxima of a dynamic limit's sides over each closed sample interval, for P motions.

    Intervals: ``I = S * (Ns - 1)``, segment-major; interval ``(i, k)`` is
    ``[t_k, t_{k+1}]`` of segment ``i``. Sides as in `jerkplan.limits.Limit.sides`.

    Attributes:
        excess: shape (P, I, K), ``sign * value - rhs`` at the interval's maximum, in the
            limit's unit: located on the exact dynamics where ``located``, else the larger
            end sample.
        time: shape (P, I, K), real time (s) of that maximum.
        located: shape (P, I, K), whether the maximum was located by the bracketing search.
        bound: shape (P, I, K), a bound on the excess over the whole interval from the
            samples alone (the larger end plus ``M2 h^2 / 8``, `jerkplan.limits.peaks`).
    """

    excess: FloatArray
    time: FloatArray
    located: NDArray[np.bool_]
    bound: FloatArray
