"""Task-space figures: the end-effector path in the inertial frame and the manipulability."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from jerkplan.output.plots._common import (
    INK,
    KNOT_COLOR,
    LINE_WIDTH,
    SIZE_DOUBLE,
    SIZE_SINGLE,
    FloatArray,
    key_handles,
    new_figure,
    no_columns,
    set_title,
    side_legend,
)
from jerkplan.output.plots.base import series_panel
from jerkplan.output.plots.targets import MarkedTarget, marked_targets
from jerkplan.output.result_data import ResultData

#: A path whose z stays within this band [m] is drawn as a planar x-y motion.
PLANAR_BAND = 1e-9
BASE_PATH_COLOR = "0.65"
AXIS_NAMES = ("x", "y", "z")


def missing_path(result: ResultData) -> str | None:
    """Why the end-effector path cannot be drawn, or None."""
    if result.ee_position is None:
        return no_columns(result, "ee_p*")
    return None


def is_planar(result: ResultData) -> bool:
    """True when the end effector (and the base, if known) stay in one z = const plane."""
    assert result.ee_position is not None
    paths = [result.ee_position]
    if result.base_position is not None:
        paths.append(result.base_position)
    return all(float(np.ptp(p[:, 2])) <= PLANAR_BAND for p in paths)


def _knot_rows(result: ResultData) -> np.ndarray[tuple[int], np.dtype[np.intp]]:
    """Row indices of the first sample of each segment after the first (the knots)."""
    return np.flatnonzero(np.diff(result.segment) != 0) + 1


def _projection(ax: Axes, result: ResultData, i: int, j: int, *, labels: bool) -> None:
    """Path projected on the (axis i, axis j) plane, start, goal and knots marked, equal scale."""
    ee = result.ee_position
    assert ee is not None
    if result.base_position is not None:
        base = result.base_position
        ax.plot(base[:, i], base[:, j], color=BASE_PATH_COLOR, lw=LINE_WIDTH, label="base origin")
        ax.plot(base[0, i], base[0, j], "o", ms=5, mfc="white", mec=BASE_PATH_COLOR)
    ax.plot(ee[:, i], ee[:, j], color=INK, lw=LINE_WIDTH, label="end effector")
    knots = _knot_rows(result)
    if knots.size:
        ax.plot(
            ee[knots, i], ee[knots, j], "D", ms=5, color=KNOT_COLOR, mec=INK, mew=0.6, label="knot"
        )
    ax.plot(ee[0, i], ee[0, j], "o", ms=8, mfc="white", mec=INK, mew=1.5, label="start")
    ax.plot(ee[-1, i], ee[-1, j], "*", ms=13, color=INK, label="goal")
    for target in marked_targets(result):
        _mark_target(ax, target, i, j)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"{AXIS_NAMES[i]} [m]")
    ax.set_ylabel(f"{AXIS_NAMES[j]} [m]")
    ax.grid(True, color="0.92", lw=0.6)
    ax.set_axisbelow(True)
    if not labels:
        for line in ax.get_lines():
            line.set_label(f"_{line.get_label()}")


TARGET_COLOR = "tab:red"


def _mark_target(ax: Axes, target: MarkedTarget, i: int, j: int) -> None:
    """A target as a cross and its position tolerance as a circle (too small to see at the
    figure's scale unless zoomed: the cross marks it)."""
    p = target.position
    label = f"{target.label} (within {target.tolerance:g} m)"
    ax.plot(p[i], p[j], "x", ms=10, mew=1.8, color=TARGET_COLOR, label=label)
    ax.add_patch(
        Circle((p[i], p[j]), target.tolerance, fill=False, ec=TARGET_COLOR, lw=0.8, ls="--")
    )


def path_figure(result: ResultData) -> Figure:
    """End-effector path in the inertial frame (1200 x 900 px).

    A planar motion is one x-y view; otherwise the x-y, x-z and y-z projections and a 3D view.
    """
    fig = new_figure(SIZE_DOUBLE)
    if is_planar(result):
        ax = fig.add_subplot()
        _projection(ax, result, 0, 1, labels=True)
        legend_axes = ax
    else:
        axes = fig.subplots(2, 2).ravel()
        for k, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
            _projection(axes[k], result, i, j, labels=k == 0)
        axes[3].remove()
        # mpl_toolkits has no type information: the 3D axes is used untyped, here only.
        ax3: Any = fig.add_subplot(2, 2, 4, projection="3d")
        _path_3d(ax3, result)
        legend_axes = axes[0]
    side_legend(legend_axes)
    set_title(fig, "End-effector path (inertial frame)", result)
    return fig


def _path_3d(ax: Any, result: ResultData) -> None:
    """3D view of the path with start, goal and knots."""
    ee = result.ee_position
    assert ee is not None
    if result.base_position is not None:
        b = result.base_position
        ax.plot(b[:, 0], b[:, 1], b[:, 2], color=BASE_PATH_COLOR, lw=LINE_WIDTH)
    ax.plot(ee[:, 0], ee[:, 1], ee[:, 2], color=INK, lw=LINE_WIDTH)
    knots = _knot_rows(result)
    if knots.size:
        k = ee[knots]
        ax.plot(k[:, 0], k[:, 1], k[:, 2], "D", ms=4, color=KNOT_COLOR, mec=INK, mew=0.6)
    ax.plot([ee[0, 0]], [ee[0, 1]], [ee[0, 2]], "o", ms=7, mfc="white", mec=INK, mew=1.5)
    ax.plot([ee[-1, 0]], [ee[-1, 1]], [ee[-1, 2]], "*", ms=11, color=INK)
    for target in marked_targets(result):
        p = target.position
        ax.plot([p[0]], [p[1]], [p[2]], "x", ms=9, mew=1.8, color=TARGET_COLOR)
    ax.set_xlabel("x [m]", fontsize=8)
    ax.set_ylabel("y [m]", fontsize=8)
    ax.set_zlabel("z [m]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.set_box_aspect((1.0, 1.0, 1.0))


def missing_manipulability(result: ResultData) -> str | None:
    """Why the manipulability figure cannot be drawn, or None."""
    if result.manipulability is None:
        return no_columns(result, "manipulability")
    return None


def manipulability_figure(result: ResultData) -> Figure:
    """Free-floating manipulability over time, zero in view (1200 x 675 px)."""
    values: FloatArray | None = result.manipulability
    assert values is not None
    fig = new_figure(SIZE_SINGLE)
    ax = fig.add_subplot()
    series_panel(ax, result, "manipulability √det(J*J*ᵀ)", values, None)
    keys = key_handles(limit=False, knots=bool(result.knot_times.size))
    if keys:
        side_legend(ax, keys, own=False)
    low = int(np.nanargmin(values))
    ax.plot(result.time[low], values[low], "v", ms=7, color=INK, zorder=3)
    set_title(
        fig,
        "Free-floating manipulability",
        result,
        f"minimum {values[low]:.3g} at t = {result.time[low]:.3g} s",
    )
    return fig
