"""The figure of a jerk-time front with a base-attitude limit: ``<stem>-front.png``.

Left, the front as `jerkplan.output.plots.front` draws it (jerk against duration); right,
each point's peak base attitude (rad, from the start attitude, over its samples) against
its duration, with the limit: what a longer motion buys in base disturbance. Size 1800 x
675 px at 150 dpi.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jerkplan.output.plots._common import INK, new_figure, save_png
from jerkplan.output.plots.front import BOUND_COLOR, END_COLOR, KNEE_COLOR, FrontPicture, _pair

FloatArray = np.ndarray


@dataclass(frozen=True)
class AttitudeSeries:
    """Each point's peak base attitude, shape (F,), rad, and the limit (rad)."""

    peaks: FloatArray
    limit: float


def draw_time_front(picture: FrontPicture, attitude: AttitudeSeries, path: Path) -> Path:
    """Draw and write the figure at ``path`` (PNG, atomically); ``picture`` has the total
    duration as its first objective. Returns ``path``."""
    fig = new_figure((12.0, 4.5))
    left, right = fig.subplots(1, 2)
    _pair(left, picture, 0, 1, legend=True)
    T = picture.objectives[:, 0]
    order = np.argsort(T, kind="stable")
    peaks = np.asarray(attitude.peaks, dtype=np.float64)
    right.plot(T[order], peaks[order], "-", color="0.75", lw=1.0, zorder=1)
    right.plot(T, peaks, "o", color=INK, ms=3.5, zorder=2, label="front's points")
    ends = sorted(set(picture.ends))
    right.plot(T[ends], peaks[ends], "s", mfc="none", mec=END_COLOR, ms=9, mew=1.5, zorder=3,
               label="ends")  # fmt: skip
    k = picture.knee
    right.plot(T[k], peaks[k], "*", color=KNEE_COLOR, ms=14, zorder=4,
               label=f"knee ({T[k]:.4g} s, {peaks[k]:.4g} rad)")  # fmt: skip
    right.axhline(attitude.limit, color=BOUND_COLOR, ls="--", lw=1.2,
                  label=f"base attitude limit {attitude.limit:.4g} rad")  # fmt: skip
    right.set_xlabel(left.get_xlabel())
    right.set_ylabel("peak base attitude [rad]")
    right.set_ylim(0.0, 1.08 * max(float(peaks.max()), attitude.limit))
    right.grid(True, color="0.92", lw=0.6, zorder=0)
    right.set_axisbelow(True)
    right.legend(fontsize=8, loc="best")
    fig.suptitle(f"Pareto front — {picture.title}", fontsize=11)
    save_png(fig, path)
    return path
