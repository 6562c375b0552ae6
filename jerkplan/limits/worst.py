"""Where and how a limit comes closest: the worst instant of one trajectory, for the report.

`worst_instant` reads one limit of one `exact` motion (`LimitSet.motion` of a single
trajectory) and says which side, channel and instant is worst, the quantity's value there,
and how that value was obtained:

- ``exact``: a polynomial extreme of q, v, a or jerk (`jerkplan.trajectory.extremes`);
- ``located``: a maximum of a dynamic quantity located between samples on the exact dynamics,
  with the time bracket of the search (`jerkplan.limits.peaks`);
- ``sampled``: the worst is a grid sample itself (an end of the motion or a knot, where the
  quantity's slope jumps); the intervals around it were searched or are covered by bounds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from jerkplan.limits.contract import Limit
from jerkplan.limits.motion import SampledMotion
from jerkplan.limits.peaks import BRACKET_DIVISIONS
from jerkplan.trajectory.spline import KnotSpline

PeakMethod = Literal["exact", "located", "sampled"]


@dataclass(frozen=True)
class WorstInstant:
    """The instant a limit of one trajectory comes closest (or is broken most).

    Attributes:
        value: the quantity there, in the limit's unit (the minimum for a lower side).
        bound: the bound it is held to.
        side: ``upper`` or ``lower``.
        channel: index of the joint (0 for a norm).
        time: s.
        method: how ``value`` was obtained (module docstring).
        bracket: (s, s), the time bracket of a located maximum, else None.
        margin_bound: a lower bound of the margin over the whole motion from the coverage
            argument (dynamic limits), in the unit; None for exact ones.
        grid_margin: the margin at the grid samples alone, in the unit.
    """

    value: float
    bound: float
    side: Literal["upper", "lower"]
    channel: int
    time: float
    method: PeakMethod
    bracket: tuple[float, float] | None
    margin_bound: float | None
    grid_margin: float


def worst_instant(limit: Limit, motion: SampledMotion, spline: KnotSpline) -> WorstInstant | None:
    """The worst instant of a set limit in a motion of ONE trajectory, or None if unset."""
    if not limit.is_set:
        return None
    channel, sign, rhs = limit.sides
    grid = limit.grid_excess(motion)
    grid_margin = float(-grid.max()) if grid.size else float("inf")
    if limit.order is not None and motion.extremes is not None:
        extremes = motion.extremes
        high = extremes.maximum[0, limit.order][:, channel]  # (S, K)
        low = extremes.minimum[0, limit.order][:, channel]
        excess = np.where(sign > 0, high, -low) - rhs
        segment, side = np.unravel_index(int(np.argmax(excess)), excess.shape)
        when = extremes.argmax if sign[side] > 0 else extremes.argmin
        t = float(when[0, limit.order, segment, channel[side]])
        time = float(spline.knot_times[segment] + spline.durations[segment] * t)
        value = float(sign[side] * (excess[segment, side] + rhs[side]))
        return WorstInstant(
            value=value,
            bound=float(sign[side] * rhs[side]),
            side="upper" if sign[side] > 0 else "lower",
            channel=int(channel[side]),
            time=time,
            method="exact",
            bracket=None,
            margin_bound=None,
            grid_margin=grid_margin,
        )
    if motion.peaks is None or limit.kind not in motion.peaks:
        return None
    peaks = motion.peaks[limit.kind]
    excess = peaks.excess[0]  # (I, K)
    interval, side = np.unravel_index(int(np.argmax(excess)), excess.shape)
    located = bool(peaks.located[0, interval, side])
    time = float(peaks.time[0, interval, side])
    Ns = spline.samples_per_segment
    segment = interval // (Ns - 1)
    on_sample = np.isclose(
        (time - spline.knot_times[segment]) / spline.durations[segment],
        spline.normalised_grid,
        rtol=0.0,
        atol=1e-12,
    ).any()
    bracket = None
    method: PeakMethod = "sampled" if (on_sample or not located) else "located"
    if method == "located":
        h = spline.durations[segment] * np.diff(spline.normalised_grid)[interval % (Ns - 1)]
        half = float(h / BRACKET_DIVISIONS)
        bracket = (time - half, time + half)
    return WorstInstant(
        value=float(sign[side] * (excess[interval, side] + rhs[side])),
        bound=float(sign[side] * rhs[side]),
        side="upper" if sign[side] > 0 else "lower",
        channel=int(channel[side]),
        time=time,
        method=method,
        bracket=bracket,
        margin_bound=float(-peaks.bound[0].max()),
        grid_margin=grid_margin,
    )
