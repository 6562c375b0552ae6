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
        group: the combination's number among the axis' combinations (by first run): the
            same combination has the same number in every quantity's panel.
    """

    label: str
    x: FloatArray
    y: FloatArray
    group: int = 0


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


@dataclass(frozen=True)
class Codes:
    """One runs.csv column as codes: ``distinct`` (k,) its texts, sorted; ``inverse`` (R,)
    each run's index into them (one sort, no loop over runs)."""

    distinct: np.ndarray
    inverse: np.ndarray

    @classmethod
    def of(cls, rows: Sequence[Mapping[str, str]], column: str) -> Codes:
        texts = np.asarray([row.get(column, "") for row in rows], dtype=str)
        distinct, inverse = np.unique(texts, return_inverse=True)
        return cls(distinct, inverse.reshape(-1).astype(np.intp))

    def first_seen(self) -> np.ndarray:
        """Shape (k,): each distinct text's rank by its first run."""
        return _first_seen(self.inverse, self.distinct.size)


def _first_seen(inverse: np.ndarray, count: int) -> np.ndarray:
    """Shape (count,): the rank of each code by the first index where ``inverse`` holds it."""
    first = np.full(count, inverse.size, dtype=np.intp)
    np.minimum.at(first, inverse, np.arange(inverse.size, dtype=np.intp))
    rank = np.empty(count, dtype=np.intp)
    rank[np.argsort(first, kind="stable")] = np.arange(count, dtype=np.intp)
    return rank


def positions(codes: Codes) -> tuple[FloatArray, list[str] | None]:
    """x of each run on an axis: the number itself, or an even spread of the distinct texts
    in the order of their first run (then those texts, else None)."""
    numbers = [to_float(str(text)) for text in codes.distinct]
    if all(number is not None for number in numbers):
        return np.array(numbers, dtype=np.float64)[codes.inverse], None
    rank = codes.first_seen()
    texts = [str(text) for text in codes.distinct[np.argsort(rank)]]
    return rank[codes.inverse].astype(np.float64), texts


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


def combinations(codes: Sequence[Codes], names: Sequence[str]) -> tuple[np.ndarray, list[str]]:
    """Each run's combination of the values of the axes ``names`` (their ``codes``), as an
    index (R,) into the combinations' labels, numbered in the order of their first run."""
    if not codes:
        return np.zeros(0, dtype=np.intp), [""]
    stacked = np.stack([c.inverse for c in codes], axis=1)  # (R, axes)
    unique, inverse = np.unique(stacked, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    rank = _first_seen(inverse, len(unique))
    order = np.argsort(rank)
    labels = [
        ", ".join(f"{name}={c.distinct[k]}" for name, c, k in zip(names, codes, combo, strict=True))
        for combo in unique[order]
    ]
    return rank[inverse], labels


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
        SweepLine(labels[int(part_g[0])], part_x, part_y, int(part_g[0]))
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


def axis_runs(
    codes: Mapping[str, Codes], axis: str, axis_keys: Sequence[str], statuses: Sequence[str]
) -> AxisRuns:
    """The runs along ``axis`` (one of ``axis_keys``, or "index"); ``codes`` holds every
    axis' column (`Codes.of`), ``statuses`` each run's status."""
    x, texts = positions(codes[axis])
    others = [key for key in axis_keys if key != axis]
    group, labels = combinations([codes[key] for key in others], others)
    if group.size == 0:
        group = np.zeros(x.size, dtype=np.intp)
    joined = np.asarray(statuses, dtype=str) == JOINED
    return AxisRuns(x, texts, group, labels, tuple(statuses), joined)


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
