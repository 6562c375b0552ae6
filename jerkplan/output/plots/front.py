"""The figure of a Pareto front: ``<stem>-front.png``.

Two objectives: the front's points joined in order, the knee and the two ends marked, and,
when the first jerk objective is one of the axes, its kinematic lower bound (a dashed line:
no trajectory meeting the limits has less) and its single-objective optimum (the LP-certified
value, or else the front's polished jerk end). Three objectives: the three pair plots
(points only: a projection of a surface is no curve), one legend below them.
Size 1200 x 675 px (two objectives) or 1800 x 675 px (three), at 150 dpi.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes

from jerkplan.output.plots._common import INK, SIZE_SINGLE, new_figure, save_png

FloatArray = np.ndarray

KNEE_COLOR = "#d62728"
END_COLOR = "#1f77b4"
BOUND_COLOR = "0.45"


@dataclass(frozen=True)
class FrontPicture:
    """What the figure shows.

    kinds, units: (M,). objectives: (F, M). knee: row. ends: row per objective, (M,).
    jerk_kind: the jerk objective of the problem; jerk_lower_bound, jerk_optimum: its LP
    bound and its single-objective optimum (None when unknown); optimum_label says which.
    title: the first line (robot and problem).
    """

    kinds: tuple[str, ...]
    units: tuple[str, ...]
    objectives: FloatArray
    knee: int
    ends: tuple[int, ...]
    jerk_kind: str
    jerk_lower_bound: float | None
    jerk_optimum: float | None
    optimum_label: str
    title: str


def _label(kind: str, unit: str) -> str:
    return f"{kind} [{unit}]"


def _pair(ax: Axes, picture: FrontPicture, i: int, j: int, legend: bool) -> None:
    F = picture.objectives
    if len(picture.kinds) == 2:  # a 2-D front is a curve; a projection of a 3-D one is not
        order = np.argsort(F[:, i], kind="stable")
        ax.plot(F[order, i], F[order, j], "-", color="0.75", lw=1.0, zorder=1)
    ax.plot(F[:, i], F[:, j], "o", color=INK, ms=3.5, zorder=2, label=f"front ({len(F)} points)")
    ends = sorted(set(picture.ends))
    ax.plot(
        F[ends, i],
        F[ends, j],
        "s",
        mfc="none",
        mec=END_COLOR,
        ms=9,
        mew=1.5,
        zorder=3,
        label="ends",
    )
    k = picture.knee
    ax.plot(
        F[k, i],
        F[k, j],
        "*",
        color=KNEE_COLOR,
        ms=14,
        zorder=4,
        label=f"knee ({', '.join(f'{v:.4g}' for v in F[k])})",
    )
    for axis, m in (("x", i), ("y", j)):
        if picture.kinds[m] != picture.jerk_kind:
            continue
        line = ax.axvline if axis == "x" else ax.axhline
        if picture.jerk_lower_bound is not None:
            line(
                picture.jerk_lower_bound,
                color=BOUND_COLOR,
                ls="--",
                lw=1.2,
                label=f"jerk lower bound {picture.jerk_lower_bound:.4g}",
            )
        if picture.jerk_optimum is not None:
            line(
                picture.jerk_optimum,
                color=END_COLOR,
                ls=":",
                lw=1.4,
                label=f"{picture.optimum_label} {picture.jerk_optimum:.4g}",
            )
    ax.set_xlabel(_label(picture.kinds[i], picture.units[i]))
    ax.set_ylabel(_label(picture.kinds[j], picture.units[j]))
    ax.grid(True, color="0.92", lw=0.6, zorder=0)
    ax.set_axisbelow(True)
    if legend:
        ax.legend(fontsize=8, loc="upper right")


def draw_front(picture: FrontPicture, path: Path) -> Path:
    """Draw and write the figure at ``path`` (PNG, atomically); returns ``path``."""
    M = len(picture.kinds)
    pairs = [(0, 1)] if M == 2 else list(combinations(range(M), 2))
    size = SIZE_SINGLE if len(pairs) == 1 else (12.0, 4.5)
    fig = new_figure(size)
    axes = fig.subplots(1, len(pairs), squeeze=False)[0]
    for ax, (i, j) in zip(axes, pairs, strict=True):
        _pair(ax, picture, i, j, legend=len(pairs) == 1)
    if len(pairs) > 1:  # one legend for the pair plots, below them
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=5, fontsize=8)
    fig.suptitle(f"Pareto front — {picture.title}", fontsize=11)
    save_png(fig, path)
    return path
