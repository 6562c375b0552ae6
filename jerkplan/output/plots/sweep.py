"""The summary figure of a sweep: objective, gap and wall time of every run against each axis.

One column of panels per axis (runs.csv's axis columns), rows objective, gap [%] and wall time
[s]. Each run is a dot coloured by its status; the line joins the median of the runs at each
axis value, so the effect of one axis shows across the others. Non-numeric axis values are
spread evenly and labelled.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Mapping, Sequence
from pathlib import Path

from matplotlib.axes import Axes

from jerkplan.output.plots._common import INK, new_figure, save_png

SWEEP_FIGURE = "sweep.png"
MAX_AXES = 6
"""Panels are drawn for the first this many axes."""
MAX_TICKS = 12
"""An axis with at most this many distinct numbers has a tick at each."""

STATUS_COLORS = {
    "feasible": "#2a9d8f",
    "infeasible": "#e76f51",
    "failed": "#9b2226",
    "interrupted": "#8d99ae",
    "pending": "#8d99ae",
}
_QUANTITIES = (
    ("objective", "objective", 1.0),
    ("gap", "gap to the bound [%]", 100.0),
    ("wall_time_s", "wall time [s]", 1.0),
)


def _float(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _positions(values: Sequence[str]) -> tuple[list[float], list[str] | None]:
    """x of each axis value: the number itself, or an even spread of the distinct texts."""
    numbers = [_float(value) for value in values]
    if all(number is not None for number in numbers):
        return [float(number) for number in numbers if number is not None], None
    labels = list(dict.fromkeys(values))
    return [float(labels.index(value)) for value in values], labels


def _panel(
    ax: Axes, rows: Sequence[Mapping[str, str]], axis: str, column: str, scale: float
) -> None:
    xs, labels = _positions([row[axis] for row in rows])
    by_x: dict[float, list[float]] = {}
    for x, row in zip(xs, rows, strict=True):
        y = _float(row[column])
        if y is None:
            continue
        ax.scatter(x, y * scale, s=18, color=STATUS_COLORS.get(row["status"], INK), zorder=3)
        by_x.setdefault(x, []).append(y * scale)
    if len(by_x) > 1:
        ordered = sorted(by_x)
        ax.plot(ordered, [statistics.median(by_x[x]) for x in ordered], color=INK, lw=1.0)
    if labels is not None:
        ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right", fontsize=7)
    elif len(set(xs)) <= MAX_TICKS:
        ax.set_xticks(sorted(set(xs)))  # the values swept, not a 0.2 grid between them
    ax.grid(True, alpha=0.3)


def write_sweep_figure(
    axis_keys: Sequence[str], rows: Sequence[Mapping[str, str]], folder: Path
) -> Path:
    """Draw the summary of ``rows`` (runs.csv rows, cells as text) into ``folder``/sweep.png.

    Returns:
        The PNG written: 3 rows of panels, one column per axis (at most `MAX_AXES`; one
        column against the run index when the sweep has no axis), 3.2 x 2.4 in per panel.
    """
    axes_shown = list(axis_keys[:MAX_AXES]) or ["index"]
    fig = new_figure((3.2 * len(axes_shown) + 0.6, 7.6))
    grid = fig.subplots(len(_QUANTITIES), len(axes_shown), squeeze=False, sharex="col")
    for col, axis in enumerate(axes_shown):
        for row_index, (column, label, scale) in enumerate(_QUANTITIES):
            ax = grid[row_index][col]
            _panel(ax, rows, axis, column, scale)
            if col == 0:
                ax.set_ylabel(label)
            if row_index == len(_QUANTITIES) - 1:
                ax.set_xlabel(axis)
    present = sorted({row["status"] for row in rows}, key=list(STATUS_COLORS).index)
    handles = [
        grid[0][0].scatter([], [], s=18, color=STATUS_COLORS[status], label=status)
        for status in present
        if status in STATUS_COLORS
    ]
    fig.legend(handles=handles, loc="outside upper right", ncols=len(handles), frameon=False)
    fig.suptitle(f"sweep: {len(rows)} runs", x=0.02, ha="left")
    path = folder / SWEEP_FIGURE
    save_png(fig, path)
    return path
