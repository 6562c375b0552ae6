"""The summary figure of a sweep: objective, gap and wall time of every run against each axis.

One column of panels per axis (runs.csv's axis columns), rows objective, gap [%] and wall time
[s]. Each run is a dot coloured by its status; the line joins the median of the runs at each
axis value, so the effect of one axis shows across the others. Non-numeric axis values are
spread evenly and labelled (every one up to `MAX_LABELS`). A panel has one artist per status,
not one per run, so 100,000 runs draw in seconds; values that are not finite or over
`MAX_DRAWN` (a gap of 1e308, in percent) are left out and counted in a note.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes

from jerkplan.output.plots._common import INK, FloatArray, new_figure, save_png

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


MAX_LABELS = 24
"""A non-numeric axis labels at most this many of its values (evenly picked)."""
MAX_DRAWN = 1e100
"""Values of larger magnitude (once scaled) are left out like NaN: an axis spanning 1e308
shows nothing, and matplotlib's tick locator overflows on it."""
OTHER = "other"
"""The legend's word for a status the figure does not know."""


def _float(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def plain_text(text: str) -> str:
    """``text`` as matplotlib draws it literally: ``$`` escaped, so that a value such as
    ``arm$^$.urdf`` is not parsed as mathtext."""
    return text.replace("$", r"\$")


def _positions(values: Sequence[str]) -> tuple[list[float], list[str] | None]:
    """x of each axis value: the number itself, or an even spread of the distinct texts."""
    numbers = [_float(value) for value in values]
    if all(number is not None for number in numbers):
        return [float(number) for number in numbers if number is not None], None
    places: dict[str, int] = {}
    for value in values:
        places.setdefault(value, len(places))
    return [float(places[value]) for value in values], list(places)


def _status_key(status: str) -> str:
    return status if status in STATUS_COLORS else OTHER


def _numbers(rows: Sequence[Mapping[str, str]], column: str) -> tuple[FloatArray, int]:
    """A column as floats (NaN where empty or not a finite number), and how many cells held
    text that is not a finite number."""
    values = np.full(len(rows), np.nan)
    bad = 0
    for i, row in enumerate(rows):
        text = row.get(column, "")
        if text:
            number = _float(text)
            if number is None:
                bad += 1
            else:
                values[i] = number
    return values, bad


def _medians(xs: FloatArray, ys: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The distinct x and the median of the y at each, by one sort (no loop over values)."""
    unique, inverse = np.unique(xs, return_inverse=True)
    order = np.lexsort((ys, inverse))
    counts = np.bincount(inverse, minlength=len(unique))
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    ordered = ys[order]
    low, high = ordered[starts + (counts - 1) // 2], ordered[starts + counts // 2]
    return unique, low / 2 + high / 2


def _panel(
    ax: Axes,
    xs: FloatArray,
    labels: list[str] | None,
    statuses: Sequence[str],
    values: tuple[FloatArray, int],
    scale: float,
) -> None:
    """One panel: one scatter per status (one artist each, whatever the number of runs),
    the median line, and a note of the values left out as not finite."""
    column, bad = values
    with np.errstate(over="ignore", invalid="ignore"):
        ys = column * scale
    finite = np.isfinite(ys) & (np.abs(ys) <= MAX_DRAWN)
    left_out = bad + int(np.count_nonzero(np.isfinite(column) & ~finite))
    status_array = np.asarray(statuses)
    for status in dict.fromkeys(statuses):
        mask = finite & (status_array == status)
        if mask.any():
            ax.scatter(
                xs[mask], ys[mask], s=18, color=STATUS_COLORS.get(status, INK), zorder=3,
                linewidths=0,
            )  # fmt: skip
    if finite.any():
        at, medians = _medians(xs[finite], ys[finite])
        if len(at) > 1:
            ax.plot(at, medians, color=INK, lw=1.0)
    if left_out:
        note = f"{left_out} not finite or over {MAX_DRAWN:.0e}, left out"
        ax.text(0.98, 0.96, note, transform=ax.transAxes, ha="right", va="top", fontsize=7)
    if labels is not None:
        step = max(1, math.ceil(len(labels) / MAX_LABELS))
        shown = range(0, len(labels), step)
        ax.set_xticks(
            list(shown), [plain_text(labels[i][:24]) for i in shown], rotation=30, ha="right",
            fontsize=7,
        )  # fmt: skip
    else:
        distinct = np.unique(xs)
        if len(distinct) <= MAX_TICKS:
            ax.set_xticks(distinct)  # the values swept, not a 0.2 grid between them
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
    statuses = [_status_key(row["status"]) for row in rows]
    columns = {column: _numbers(rows, column) for column, _, _ in _QUANTITIES}
    for col, axis in enumerate(axes_shown):
        positions, labels = _positions([row.get(axis, "") for row in rows])
        xs = np.asarray(positions, dtype=np.float64)
        for row_index, (column, label, scale) in enumerate(_QUANTITIES):
            ax = grid[row_index][col]
            _panel(ax, xs, labels, statuses, columns[column], scale)
            if col == 0:
                ax.set_ylabel(label)
            if row_index == len(_QUANTITIES) - 1:
                ax.set_xlabel(plain_text(axis))
    order = [*STATUS_COLORS, OTHER]
    present = sorted(set(statuses), key=order.index)
    handles = [
        grid[0][0].scatter([], [], s=18, color=STATUS_COLORS.get(status, INK), label=status)
        for status in present
    ]
    fig.legend(handles=handles, loc="outside upper right", ncols=len(handles), frameon=False)
    fig.suptitle(f"sweep: {len(rows)} runs", x=0.02, ha="left")
    path = folder / SWEEP_FIGURE
    save_png(fig, path)
    return path
