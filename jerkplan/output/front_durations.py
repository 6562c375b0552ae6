"""The durations of a jerk-time front's point, for ``evaluate --front FILE --pick K``.

A front solved with the ``time`` objective has one total per point (its ``time`` column,
s) and one split for all (``time.fractions`` of the ``<stem>.json`` beside
``<stem>-front.csv``): a point's durations are its total times the split, as the solve
planned it (`jerkplan.planning.time_front`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jerkplan.errors import InputError
from jerkplan.output.front import read_front
from jerkplan.output.front_reader import picked_csv
from jerkplan.output.paths import summary_path
from jerkplan.problem.free_durations import TIME_OBJECTIVE
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.problem.schema_errors import format_field
from jerkplan.problem.yaml_source import read_yaml_mapping

FRACTIONS_FIELD = ("time", "fractions")


def front_point_durations(path: Path, problem: Problem, pick: int) -> FloatArray:
    """The durations (m+1,), s, of point ``pick`` of the jerk-time front CSV ``path``.

    Raises:
        InputError: the CSV has no ``time`` column, or the result.json beside it no
            ``time.fractions`` of m+1 positive numbers (naming the file and field).
    """
    table = read_front(Path(path), problem)
    if TIME_OBJECTIVE not in table.kinds:
        raise InputError(
            "expected a front of the time objective (a time column), found the objectives "
            + ", ".join(table.kinds),
            file=path,
            field=TIME_OBJECTIVE,
        )
    total = float(table.objectives[pick, table.kinds.index(TIME_OBJECTIVE)])
    beside = summary_path(picked_csv(Path(path)))
    document = read_yaml_mapping(beside, what="front result", allow_large_json=True)
    block = document.data.get("time")
    fractions = block.get("fractions") if isinstance(block, dict) else None
    count = problem.spline.n_knots + 1
    if not (
        isinstance(fractions, list)
        and len(fractions) == count
        and all(isinstance(f, int | float) and not isinstance(f, bool) and f > 0 for f in fractions)
    ):
        raise InputError(
            f"expected the front's split: {count} positive fractions (one per segment), "
            f"found {fractions!r}",
            file=beside,
            line=document.line_of(FRACTIONS_FIELD),
            field=format_field(FRACTIONS_FIELD),
        )
    return total * np.asarray(fractions, dtype=np.float64)
