"""Free segment durations: ``task.durations`` written as a mapping (docs/formats.md).

``task.durations`` stays a list of m+1 durations or one total split evenly (fixed, as
before). Written as a mapping it makes the durations a decision of an outer search::

    durations:
      total: 6                 # s, fixed; or {min: 3, max: 8}: free within the range
      split: even              # | [0.3, 0.4, 0.3] (fractions, summing to 1) | free
      min_segment: 0.2         # s, the shortest segment a free split may make (default 1 ms)
      points: 20               # totals a jerk-time front is solved at (default 20)

The inner problem at each set of durations is the fixed-duration problem of today, with
every guarantee it has; `jerkplan.planning.duration_search` is the outer search.
This module holds the file's block (`FreeDurationsBlock`, checked without a robot) and its
resolution (`FreeDurations`, numbers only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    field_validator,
    model_validator,
)

from jerkplan.problem.values import MAX_SEGMENT_S, MIN_SEGMENT_S, Durations, Number, SubfieldError
from jerkplan.problem.values import _number as parse_number_at
from jerkplan.trajectory.objectives import JERK_OBJECTIVES

FloatArray = NDArray[np.float64]

FRACTION_SUM_TOLERANCE = 1e-6
"""Given split fractions must sum to 1 within this (they are then normalised exactly)."""

DEFAULT_POINTS = 20
"""Totals a jerk-time front is solved at when ``points`` is not given."""

TIME_OBJECTIVE = "time"
"""The objective kind of the total duration, s."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class TotalRange(_Strict):
    """A free total duration: ``min`` <= T <= ``max``, s."""

    min: Annotated[Number, Field(gt=0)]
    max: Annotated[Number, Field(gt=0)]

    @model_validator(mode="after")
    def _ordered(self) -> TotalRange:
        if not self.min < self.max:
            raise ValueError(
                f"expected min below max, found min {self.min:g} s and max {self.max:g} s"
            )
        return self


def _split(value: Any) -> Any:
    if isinstance(value, str):
        if value in ("even", "free"):
            return value
        raise SubfieldError(f"expected 'even', 'free' or a list of fractions, found {value!r}")
    if not isinstance(value, list) or not value:
        raise SubfieldError(f"expected 'even', 'free' or a list of fractions, found {value!r}")
    fractions = tuple(parse_number_at(item, (index,)) for index, item in enumerate(value))
    for index, fraction in enumerate(fractions):
        if not fraction > 0.0:
            raise SubfieldError(f"a fraction must be > 0, found {fraction:g}", (index,))
    total = math.fsum(fractions)
    if abs(total - 1.0) > FRACTION_SUM_TOLERANCE:
        raise SubfieldError(f"the fractions must sum to 1, found a sum of {total:.9g}")
    return fractions


class FreeDurationsBlock(_Strict):
    """``task.durations`` as a mapping: a total (fixed or a range) and how it is split."""

    total: Annotated[
        Annotated[Number, Tag("one-total")] | Annotated[TotalRange, Tag("total-range")],
        Discriminator(lambda value: "total-range" if isinstance(value, dict) else "one-total"),
    ]
    split: Annotated[Literal["even", "free"] | tuple[float, ...], Field(validate_default=True)] = (
        "even"
    )
    min_segment: Annotated[Number, Field(ge=MIN_SEGMENT_S, le=MAX_SEGMENT_S)] = MIN_SEGMENT_S
    points: Annotated[int, Field(ge=2, le=200, strict=True)] = DEFAULT_POINTS

    @field_validator("split", mode="before")
    @classmethod
    def _split_value(cls, value: Any) -> Any:
        return _split(value)

    @field_validator("total", mode="before")
    @classmethod
    def _total_value(cls, value: Any) -> Any:
        if isinstance(value, dict | TotalRange):
            return value
        total = parse_number_at(value, ())
        if not total > 0.0:
            raise SubfieldError(f"a total duration must be > 0 s, found {total:g}")
        return total


def _kind(value: Any) -> str:
    return "free-durations" if isinstance(value, dict) else "fixed-durations"


# the tags are not identifiers, so that error locations drop them (schema_errors._data_path)
DurationsField = Annotated[
    Annotated[Durations, Tag("fixed-durations")]
    | Annotated[FreeDurationsBlock, Tag("free-durations")],
    Discriminator(_kind),
]
"""``task.durations``: a list or a total (fixed, as before), or a `FreeDurationsBlock`."""


@dataclass(frozen=True)
class FreeDurations:
    """Resolved free durations (``split`` free: ``fractions`` is the even start).

    Attributes:
        total_min, total_max: s, the range of the total (equal when the total is fixed).
        split: ``even``, ``given`` or ``free``.
        fractions: the split, shape (m+1,), summing to 1 (even for ``free``).
        min_segment: s, the shortest segment.
        points: totals of a jerk-time front.
    """

    total_min: float
    total_max: float
    split: Literal["even", "given", "free"]
    fractions: FloatArray
    min_segment: float
    points: int

    @property
    def total_free(self) -> bool:
        return self.total_max > self.total_min

    @property
    def n_segments(self) -> int:
        return int(self.fractions.shape[0])

    def config(self) -> dict[str, Any]:
        """JSON-ready, as result.json's ``config.task.free_durations`` writes it."""
        return {
            "total": {"min": self.total_min, "max": self.total_max},
            "split": self.split,
            "fractions": None if self.split == "free" else self.fractions.tolist(),
            "min_segment": self.min_segment,
            "points": self.points,
        }


def resolve_free(block: FreeDurationsBlock, n_segments: int) -> FreeDurations:
    """The block's numbers for ``n_segments`` segments; raises SubfieldError (path below
    ``task.durations``) for a split of the wrong length or segments outside the range."""
    if isinstance(block.total, TotalRange):
        low, high = float(block.total.min), float(block.total.max)
    else:
        low = high = float(block.total)
    if isinstance(block.split, tuple):
        if len(block.split) != n_segments:
            raise SubfieldError(
                f"expected {n_segments} fractions (knots + 1 segments), found {len(block.split)}",
                ("split",),
            )
        fractions = np.array(block.split, dtype=np.float64)
        fractions = fractions / fractions.sum()
        split: Literal["even", "given", "free"] = "given"
    else:
        fractions = np.full(n_segments, 1.0 / n_segments)
        split = block.split
    min_segment = float(block.min_segment)
    if n_segments * min_segment > high:
        raise SubfieldError(
            f"{n_segments} segments of at least min_segment {min_segment:g} s need a total of "
            f"{n_segments * min_segment:g} s, above the largest total {high:g} s",
            ("min_segment",),
        )
    shortest = low * float(fractions.min()) if split != "free" else min_segment
    longest = high * float(fractions.max()) if split != "free" else high
    if shortest < min_segment and split != "free":
        raise SubfieldError(
            f"the split makes a segment of {shortest:g} s at the smallest total, below "
            f"min_segment {min_segment:g} s",
            ("split",),
        )
    if not shortest >= MIN_SEGMENT_S or longest > MAX_SEGMENT_S:
        raise SubfieldError(
            f"segments from {shortest:g} s to {longest:g} s are outside the range jerkplan "
            f"plans in, {MIN_SEGMENT_S:g} s to {MAX_SEGMENT_S:g} s per segment",
            ("total",),
        )
    return FreeDurations(low, high, split, fractions, min_segment, int(block.points))


def check_time_objectives(
    kinds: tuple[str, ...], free: FreeDurations | None
) -> tuple[tuple[str | int, ...], str] | None:
    """Where and why the objectives and the durations do not go together, or None.

    ``time`` needs a free total; in a list it goes with exactly one jerk objective (a
    jerk-time front); a free split needs ``time`` (it is searched for the shortest motion).
    """
    if TIME_OBJECTIVE in kinds:
        if free is None or not free.total_free:
            return ("objective",), (
                "objective time needs a free total: task.durations as "
                "{total: {min: ..., max: ...}, split: ...}"
            )
        others = [kind for kind in kinds if kind != TIME_OBJECTIVE]
        if len(others) > 1 or (others and others[0] not in JERK_OBJECTIVES):
            return ("objective",), (
                "time goes alone or with one jerk objective ("
                + ", ".join(JERK_OBJECTIVES)
                + f"), found {', '.join(kinds)}"
            )
    elif free is not None and free.split == "free":
        return ("task", "durations", "split"), (
            "a free split is searched for the shortest motion: add objective time, or give "
            "split even or a list of fractions"
        )
    return None
