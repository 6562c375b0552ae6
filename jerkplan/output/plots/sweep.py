"""The summary figure of a sweep: objective, gap and wall time of every run against each axis.

One column of panels per axis (runs.csv's axis columns), rows objective, gap [%] and wall time
[s]. Each run is a dot coloured by its status (an infeasible run a cross, a failed one a
diamond); one line per value of the other axes joins its feasible runs along the axis
(:mod:`jerkplan.output.plots.sweep_data`), so the effect of one axis shows with the others
held; runs of other statuses are marked, never joined. A panel whose values span decades is
drawn on a log scale. Non-numeric axis values are spread evenly and labelled (every one up to
`MAX_LABELS`). A panel has one artist per status, not one per run, and its lines are one
artist each up to `MAX_LINES` (with a legend) or one in all beyond, so 100,000 runs draw in
seconds; values that are not finite or over `MAX_DRAWN` (a gap of 1e308, in percent) are left
out and counted in a note.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes

from jerkplan.output.plots._common import INK, new_figure, save_png
from jerkplan.output.plots.sweep_data import (
    MAX_DRAWN,
    Codes,
    PanelData,
    axis_runs,
    numbers,
    panel_data,
)

SWEEP_FIGURE = "sweep.png"
MAX_AXES = 6
"""Panels are drawn for the first this many axes."""
MAX_TICKS = 12
"""An axis with at most this many distinct numbers has a tick at each."""
MAX_LINES = 10
"""A panel with at most this many lines draws each in its own colour, with a legend; more
are drawn thin and grey, as one artist."""

STATUS_COLORS = {
    "feasible": "#2a9d8f",
    "infeasible": "#e76f51",
    "failed": "#9b2226",
    "interrupted": "#8d99ae",
    "pending": "#8d99ae",
}
STATUS_MARKERS = {"feasible": "o", "infeasible": "X", "failed": "D"}
"""The dot of each status (others: a small square)."""
_QUANTITIES = (
    ("objective", "objective", 1.0),
    ("gap", "gap to the bound [%]", 100.0),
    ("wall_time_s", "wall time [s]", 1.0),
)


MAX_LABELS = 24
"""A non-numeric axis labels at most this many of its values (evenly picked)."""
OTHER = "other"
"""The legend's word for a status the figure does not know."""


def plain_text(text: str) -> str:
    """``text`` as matplotlib draws it literally: ``$`` escaped, so that a value such as
    ``arm$^$.urdf`` is not parsed as mathtext."""
    return text.replace("$", r"\$")


def _status_key(status: str) -> str:
    return status if status in STATUS_COLORS else OTHER


def _lines(ax: Axes, panel: PanelData, legend: bool) -> None:
    """The panel's lines: each in its colour (and labelled) up to `MAX_LINES`, else all in
    one grey artist (NaN between two lines lifts the pen)."""
    if not panel.lines:
        return
    if len(panel.lines) <= MAX_LINES:
        palette = colormaps["tab10"]
        for line in panel.lines:  # a combination's colour is the same down the column
            label = plain_text(line.label[:48]) if line.label else None
            color = palette(line.group % 10)
            ax.plot(line.x, line.y, color=color, lw=1.0, zorder=4, label=label)
        if legend and len(panel.lines) > 1:
            ax.legend(fontsize=6, frameon=False, loc="upper right")  # "best" scans every dot
        return
    gap = np.array([np.nan])
    xs = np.concatenate([part for line in panel.lines for part in (line.x, gap)])
    ys = np.concatenate([part for line in panel.lines for part in (line.y, gap)])
    ax.plot(xs, ys, color=INK, lw=0.5, alpha=0.35, zorder=4)
    ax.text(
        0.02, 0.96, f"{len(panel.lines)} lines, one per value of the other axes",
        transform=ax.transAxes, ha="left", va="top", fontsize=7,
    )  # fmt: skip


def _panel(ax: Axes, panel: PanelData, labels: list[str] | None, legend: bool) -> None:
    """One panel: one scatter per status (one artist each, whatever the number of runs),
    the lines of the other axes' values, the scales, and a note of the values left out."""
    shown = np.isfinite(panel.y)
    status_array = np.asarray(panel.statuses, dtype=object)
    for status in dict.fromkeys(panel.statuses):
        mask = shown & (status_array == status)
        if mask.any():
            key = _status_key(status)
            ax.scatter(
                panel.x[mask], panel.y[mask], s=18 if key == "feasible" else 26,
                color=STATUS_COLORS.get(status, INK), marker=STATUS_MARKERS.get(status, "s"),
                zorder=3, linewidths=0,
            )  # fmt: skip
    _lines(ax, panel, legend)
    if panel.x_scale == "log":
        ax.set_xscale("log")
    if panel.y_scale == "log":
        ax.set_yscale("log")
    elif panel.y_scale == "symlog":
        ax.set_yscale("symlog", linthresh=panel.y_linthresh or 1.0)
    if panel.left_out:
        note = f"{panel.left_out} not finite or over {MAX_DRAWN:.0e}, left out"
        ax.text(0.98, 0.96, note, transform=ax.transAxes, ha="right", va="top", fontsize=7)
    if labels is not None:
        step = max(1, math.ceil(len(labels) / MAX_LABELS))
        ticks = range(0, len(labels), step)
        ax.set_xticks(
            list(ticks), [plain_text(labels[i][:24]) for i in ticks], rotation=30, ha="right",
            fontsize=7,
        )  # fmt: skip
    else:
        distinct = np.unique(panel.x[np.isfinite(panel.x)])
        if len(distinct) <= MAX_TICKS:
            ax.set_xticks(distinct, [f"{v:g}" for v in distinct])  # the values swept
            if panel.x_scale == "log":
                ax.minorticks_off()
    ax.grid(True, alpha=0.3)


def sweep_panels(
    axis_keys: Sequence[str], rows: Sequence[Mapping[str, str]]
) -> list[list[tuple[PanelData, list[str] | None]]]:
    """The data of every panel, ``[quantity][axis]`` (objective, gap, wall time; the first
    `MAX_AXES` axes, or the run index when there is none), as `write_sweep_figure` draws it."""
    axes_shown = list(axis_keys[:MAX_AXES]) or ["index"]
    columns = {column: numbers(rows, column) for column, _, _ in _QUANTITIES}
    codes = {key: Codes.of(rows, key) for key in dict.fromkeys([*axis_keys, *axes_shown])}
    statuses = [row.get("status", "") for row in rows]
    along = [axis_runs(codes, axis, axis_keys, statuses) for axis in axes_shown]
    return [
        [(panel_data(runs, columns[column], scale), runs.texts) for runs in along]
        for column, _, scale in _QUANTITIES
    ]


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
    panels = sweep_panels(axis_keys, rows)
    for row_index, (_, label, _) in enumerate(_QUANTITIES):
        for col, axis in enumerate(axes_shown):
            ax = grid[row_index][col]
            panel, labels = panels[row_index][col]
            _panel(ax, panel, labels, legend=row_index == 0)
            if col == 0:
                ax.set_ylabel(label)
            if row_index == len(_QUANTITIES) - 1:
                ax.set_xlabel(plain_text(axis))
    statuses = [_status_key(row["status"]) for row in rows]
    order = [*STATUS_COLORS, OTHER]
    present = sorted(set(statuses), key=order.index)
    handles = [
        grid[0][0].scatter(
            [],
            [],
            s=18,
            color=STATUS_COLORS.get(status, INK),
            marker=STATUS_MARKERS.get(status, "s"),
            label=status,
        )
        for status in present
    ]
    fig.legend(handles=handles, loc="outside upper right", ncols=len(handles), frameon=False)
    fig.suptitle(
        f"sweep: {len(rows)} runs; a line per value of the other axes joins feasible runs",
        x=0.02, ha="left",
    )  # fmt: skip
    path = folder / SWEEP_FIGURE
    save_png(fig, path)
    return path
