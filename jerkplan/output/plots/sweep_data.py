"""What the sweep figure draws, as data: per axis and quantity, the runs, the lines, the scales.

A panel plots one quantity (objective, gap, wall time) against one axis of the sweep. Its
lines: one per value of the other axes (each combination of their values), through that
combination's feasible runs in the order of the axis; runs of any other status are marked,
never joined, so a line shows the effect of one axis with the others held, never a median
of runs that differ in them. Where the same combination ran more than once at one axis
value, the line passes through the median of those runs.

Scales: a numeric axis whose values are all positive and span `DECADES` decades or more is
drawn on a log scale; so is a quantity whose positive values do, on a symmetric-log scale
(linear below its smallest positive value) when it also holds zeros (a gap of 0: certified).

Everything is computed over whole arrays (one sort per panel), not per run.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from jerkplan.output.plots._common import FloatArray

DECADES = 2.0
"""Values whose largest over smallest (positive) is at least 10**DECADES get a log scale."""
MAX_DRAWN = 1e100
"""Values of larger magnitude (once scaled) are left out like NaN: an axis spanning 1e308
shows nothing, and matplotlib's tick locator overflows on it."""
JOINED = "feasible"
"""The one status whose runs the lines join."""

Scale = Literal["linear", "log", "symlog"]


@dataclass(frozen=True)
class SweepLine:
    """One combination of the other axes' values, through its feasible runs.

    Attributes:
        label: ``key=value`` of each other axis, ``", "``-joined ("" without other axes).
        x: shape (k,), increasing axis positions; y: shape (k,), the quantity (scaled).
    """

    label: str
    x: FloatArray
    y: FloatArray


@dataclass(frozen=True)
class PanelData:
    """One panel: a quantity against an axis.

    Attributes:
        x: shape (R,), each run's position on the axis (the number, or the index of its text
            among the distinct texts when the axis is not numeric).
        y: shape (R,), the quantity, scaled; NaN where left out (empty, not finite, over
            `MAX_DRAWN`).
        statuses: (R,) each run's status.
        lines: the combinations of the other axes with feasible runs at two or more axis
            values, in the order of their first run.
        x_scale, y_scale: "linear", "log" or "symlog"; y_linthresh: the symlog's linear range
            (the smallest positive value), else None.
        left_out: runs with a cell that is not a finite number or over `MAX_DRAWN`.
    """

    x: FloatArray
    y: FloatArray
    statuses: tuple[str, ...]
    lines: tuple[SweepLine, ...]
    x_scale: Scale
    y_scale: Scale
    y_linthresh: float | None
    left_out: int


def to_float(text: str) -> float | None:
    """A cell as a finite float, or None."""
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def positions(values: Sequence[str]) -> tuple[FloatArray, list[str] | None]:
    """x of each axis value: the number itself, or an even spread of the distinct texts (then
    the texts in order, else None)."""
    numbers = [to_float(value) for value in values]
    if all(number is not None for number in numbers):
        return np.array(numbers, dtype=np.float64), None
    places: dict[str, int] = {}
    for value in values:
        places.setdefault(value, len(places))
    return np.array([places[value] for value in values], dtype=np.float64), list(places)


def numbers(rows: Sequence[Mapping[str, str]], column: str) -> tuple[FloatArray, int]:
    """A column as floats (NaN where empty or not a finite number), and how many cells held
    text that is not a finite number."""
    values = np.full(len(rows), np.nan)
    bad = 0
    for i, row in enumerate(rows):
        text = row.get(column, "")
        if text:
            number = to_float(text)
            if number is None:
                bad += 1
            else:
                values[i] = number
    return values, bad


def spans_decades(values: FloatArray) -> bool:
    """Whether the positive ``values`` (finite) span `DECADES` decades or more."""
    positive = values[values > 0.0]
    if positive.size < 2:
        return False
    return bool(math.log10(float(positive.max()) / float(positive.min())) >= DECADES)


def value_scale(values: FloatArray) -> tuple[Scale, float | None]:
    """The scale for finite ``values``: log when all positive and spanning decades; symlog
    (linear below the smallest positive) when the positive ones do and the rest are zeros."""
    if values.size == 0 or np.any(values < 0.0) or not spans_decades(values):
        return "linear", None
    if np.all(values > 0.0):
        return "log", None
    return "symlog", float(values[values > 0.0].min())


def _medians(keys: np.ndarray, ys: FloatArray) -> tuple[np.ndarray, FloatArray]:
    """The distinct ``keys`` (sorted) and the median of the ``ys`` at each, by one sort."""
    unique, inverse = np.unique(keys, return_inverse=True)
    order = np.lexsort((ys, inverse))
    counts = np.bincount(inverse, minlength=len(unique))
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    ordered = ys[order]
    low, high = ordered[starts + (counts - 1) // 2], ordered[starts + counts // 2]
    return unique, low / 2 + high / 2


def combinations(
    rows: Sequence[Mapping[str, str]], others: Sequence[str]
) -> tuple[np.ndarray, list[str]]:
    """Each run's combination of the ``others`` axes' values, as an index (R,) into the
    labels of the combinations, numbered in the order of their first run."""
    keys = ["\x1f".join(row.get(axis, "") for axis in others) for row in rows]
    places: dict[str, int] = {}
    index = np.array([places.setdefault(key, len(places)) for key in keys], dtype=np.intp)
    labels = [", ".join(f"{a}={v}" for a, v in zip(others, key.split("\x1f"), strict=True))
              if others else "" for key in places]  # fmt: skip
    return index, labels


def lines_of(
    group: np.ndarray, labels: Sequence[str], x: FloatArray, y: FloatArray, joined: np.ndarray
) -> tuple[SweepLine, ...]:
    """One `SweepLine` per combination with joined runs at two or more distinct x: the median
    of its runs' y at each x. ``group`` (R,) indexes ``labels``; ``joined`` (R,) bool."""
    keep = joined & np.isfinite(x) & np.isfinite(y)
    if not keep.any():
        return ()
    g, xs, ys = group[keep], x[keep], y[keep]
    _, x_index = np.unique(xs, return_inverse=True)
    width = int(x_index.max()) + 1
    cells, medians = _medians(g.astype(np.int64) * width + x_index, ys)
    cell_group = cells // width
    x_values = np.unique(xs)[cells % width]
    bounds = np.flatnonzero(np.diff(cell_group)) + 1
    parts = zip(
        np.split(cell_group, bounds),
        np.split(x_values, bounds),
        np.split(medians, bounds),
        strict=True,
    )  # the cells are sorted by combination (numbered by first run), then by x
    return tuple(
        SweepLine(labels[int(part_g[0])], part_x, part_y)
        for part_g, part_x, part_y in parts
        if part_x.size >= 2
    )


@dataclass(frozen=True)
class AxisRuns:
    """What every panel of one axis shares: each run's position, combination and status.

    Attributes:
        x: shape (R,), as `positions` gives it; texts: the axis' texts, or None (numeric).
        group: shape (R,), each run's combination of the other axes, indexing ``labels``.
        statuses: (R,) each run's status; joined: shape (R,), whether its status is `JOINED`.
    """

    x: FloatArray
    texts: list[str] | None
    group: np.ndarray
    labels: list[str]
    statuses: tuple[str, ...]
    joined: np.ndarray


def axis_runs(rows: Sequence[Mapping[str, str]], axis: str, axis_keys: Sequence[str]) -> AxisRuns:
    """The runs of ``rows`` along ``axis`` (one of ``axis_keys``, or "index")."""
    x, texts = positions([row.get(axis, "") for row in rows])
    group, labels = combinations(rows, [key for key in axis_keys if key != axis])
    statuses = tuple(row.get("status", "") for row in rows)
    joined = np.array([status == JOINED for status in statuses], dtype=bool)
    return AxisRuns(x, texts, group, labels, statuses, joined)


def panel_data(runs: AxisRuns, values: tuple[FloatArray, int], scale: float) -> PanelData:
    """The panel of the quantity ``values`` (a column as `numbers` gives it, times ``scale``)
    against the axis of ``runs``."""
    column, bad = values
    with np.errstate(over="ignore", invalid="ignore"):
        y = column * scale
    shown = np.isfinite(y) & (np.abs(y) <= MAX_DRAWN)
    left_out = bad + int(np.count_nonzero(np.isfinite(column) & ~shown))
    y = np.where(shown, y, np.nan)
    lines = lines_of(runs.group, runs.labels, runs.x, y, runs.joined)
    x_scale: Scale = "linear"
    if runs.texts is None and np.all(runs.x > 0.0) and spans_decades(runs.x):
        x_scale = "log"
    y_scale, linthresh = value_scale(y[shown])
    return PanelData(runs.x, y, runs.statuses, lines, x_scale, y_scale, linthresh, left_out)
