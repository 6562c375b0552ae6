"""The segment durations a knot file was planned at, for ``evaluate``.

A ``result.json`` records the durations its knots were solved at: ``config.task.durations``
(m+1 segments, s) and, equivalently, ``knots.time`` (the m inter-knot times, s). For a problem
with fixed durations they must be the problem's (knots planned at other durations are another
trajectory); for a problem with free durations (``task.durations`` as a mapping) they are the
durations to evaluate at, and must fit the mapping (total in its range, the split it names,
no segment below ``min_segment``). A knot file with only ``q`` and ``v`` records none.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from jerkplan.errors import InputError
from jerkplan.problem.free_durations import TIME_OBJECTIVE, FreeDurations
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.problem.schema_errors import format_field
from jerkplan.problem.yaml_source import FieldPath, YamlDocument, read_yaml_mapping

RELATIVE_TOLERANCE = 1e-9
"""Durations and knot times agree when within this of the total (result.json's numbers are
exact; a hand-edited or re-serialised file may round them)."""

DURATIONS_FIELD: FieldPath = ("config", "task", "durations")
TIMES_FIELD: FieldPath = ("knots", "time")


def _error(document: YamlDocument, where: FieldPath, message: str) -> InputError:
    return InputError(
        message, file=document.path, line=document.line_of(where), field=format_field(where)
    )


def _numbers(document: YamlDocument, where: FieldPath, count: int) -> FloatArray | None:
    """The list of ``count`` finite numbers at ``where``, or None when the key is absent;
    InputError when it is there but is not such a list."""
    container: Any = document.data
    for part in where:
        if not isinstance(container, dict) or part not in container:
            return None
        container = container[part]
    ok = isinstance(container, list) and len(container) == count
    if ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in container):
        values = np.array(container, dtype=np.float64)
        if np.all(np.isfinite(values)):
            return values
    found = f"{len(container)} items" if isinstance(container, list) else repr(container)
    raise _error(document, where, f"expected a list of {count} numbers (s), found {found}")


def _text(values: FloatArray) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in values) + "]"


def recorded_durations(document: YamlDocument, problem: Problem) -> FloatArray | None:
    """The durations, shape (m+1,), s, a result.json's knots were planned at: its
    ``config.task.durations``, checked against its ``knots.time``; None for a knot file
    that records none (``q`` and ``v`` only, or a result.json without them)."""
    if not isinstance(document.data.get("knots"), dict):
        return None
    m = problem.spline.n_knots
    durations = _numbers(document, DURATIONS_FIELD, m + 1)
    times = _numbers(document, TIMES_FIELD, m)
    if durations is None:
        return None
    if np.any(durations <= 0.0):
        found = _text(durations)
        raise _error(document, DURATIONS_FIELD, f"expected durations > 0 s, found {found}")
    if times is not None:
        expected = np.cumsum(durations)[:-1]
        if np.any(np.abs(times - expected) > RELATIVE_TOLERANCE * durations.sum()):
            raise _error(
                document,
                TIMES_FIELD,
                f"expected the inter-knot times {_text(expected)} s of config.task.durations "
                f"{_text(durations)} s, found {_text(times)} s",
            )
    return durations


def _check_fixed(document: YamlDocument, problem: Problem) -> None:
    """InputError naming the file's field when it records other durations than the fixed
    ones of ``problem``."""
    own = problem.spline.durations
    tolerance = RELATIVE_TOLERANCE * float(own.sum())
    m = problem.spline.n_knots
    durations = _numbers(document, DURATIONS_FIELD, m + 1)
    times = _numbers(document, TIMES_FIELD, m)
    hint = (
        "the knots were planned at other durations: evaluate them with the problem they "
        "were solved for, or --set task.durations=[...] to theirs"
    )
    if times is not None and np.any(np.abs(times - np.cumsum(own)[:-1]) > tolerance):
        raise _error(
            document,
            TIMES_FIELD,
            f"expected the problem's inter-knot times {_text(np.cumsum(own)[:-1])} s, found "
            f"{_text(times)} s; {hint}",
        )
    if durations is not None and np.any(np.abs(durations - own) > tolerance):
        raise _error(
            document,
            DURATIONS_FIELD,
            f"expected the problem's durations {_text(own)} s, found {_text(durations)} s; {hint}",
        )


def check_free(
    durations: FloatArray, free: FreeDurations, document: YamlDocument | None = None
) -> None:
    """InputError (naming ``config.task.durations`` of ``document`` when given) when
    ``durations`` (m+1,) do not fit the free durations ``free``: total outside its range,
    another split than the one given, or a segment shorter than ``min_segment``."""
    total = float(durations.sum())
    tolerance = RELATIVE_TOLERANCE * total
    trouble = None
    if durations.shape != free.fractions.shape:
        trouble = f"expected {free.n_segments} durations, found {durations.shape[0]}"
    elif not free.total_min - tolerance <= total <= free.total_max + tolerance:
        trouble = (
            f"expected a total in [{free.total_min:g}, {free.total_max:g}] s (the problem's "
            f"task.durations.total), found {total:.9g} s"
        )
    elif free.split != "free" and np.any(np.abs(durations - total * free.fractions) > tolerance):
        trouble = (
            f"expected the split {_text(free.fractions)} of the problem's task.durations, "
            f"found durations {_text(durations)} s"
        )
    elif np.any(durations < free.min_segment - tolerance):
        trouble = (
            f"expected every segment at least min_segment {free.min_segment:g} s, found "
            f"{_text(durations)} s"
        )
    if trouble is None:
        return
    if document is None:
        raise InputError(trouble, field="durations")
    raise _error(document, DURATIONS_FIELD, trouble)


def knot_durations(path: Path, problem: Problem) -> FloatArray | None:
    """The durations, shape (m+1,), s, to evaluate the knot file ``path`` of ``problem`` at:
    None when the problem's durations are not searched (fixed, or free without the ``time``
    objective: the problem's own, which the file must not contradict); else the file's
    (`recorded_durations`), checked against the problem's range.

    Raises:
        InputError: the file records other durations than a fixed-duration problem's (field
            ``knots.time`` or ``config.task.durations``), or durations outside a free
            problem's range, or none at all for a free problem (field ``task.durations``).
    """
    document = read_yaml_mapping(Path(path), what="knots file", allow_large_json=True)
    free = problem.free_durations
    if free is None or TIME_OBJECTIVE not in problem.objectives:
        _check_fixed(document, problem)
        return None
    durations = recorded_durations(document, problem)
    if durations is None:
        raise InputError(
            "the durations are free (a mapping): evaluate needs the durations the knots were "
            "planned at, which a result.json of the solve records (config.task.durations); "
            "or give fixed ones with --set task.durations=[...]",
            file=problem.path,
            field="task.durations",
        )
    check_free(durations, free, document)
    return durations
