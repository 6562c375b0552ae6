"""Read a knot set for ``evaluate``: YAML or JSON with ``q`` and ``v``, or a ``result.json``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from jerkplan.errors import InputError
from jerkplan.problem.expressions import ExpressionError, parse_number
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.problem.schema_errors import format_field
from jerkplan.problem.yaml_source import FieldPath, YamlDocument, read_yaml_mapping


def _matrix(
    document: YamlDocument,
    prefix: FieldPath,
    key: str,
    rows: int,
    columns: int,
    joint_names: tuple[str, ...],
) -> FloatArray:
    container: Any = document.data
    for part in prefix:
        container = container[part]
    where = (*prefix, key)

    def error(message: str, *parts: int) -> InputError:
        path = (*where, *parts)
        return InputError(
            message, file=document.path, line=document.line_of(path), field=format_field(path)
        )

    if key not in container:
        raise error(f"missing: expected {rows} rows (one per inter-knot) of {columns} numbers")
    value = container[key]
    if not isinstance(value, list) or len(value) != rows:
        found = f"{len(value)} rows" if isinstance(value, list) else repr(value)
        raise error(f"expected {rows} rows (one per inter-knot of the problem), found {found}")
    out = np.empty((rows, columns))
    for i, row in enumerate(value):
        if not isinstance(row, list) or len(row) != columns:
            found = f"{len(row)} numbers" if isinstance(row, list) else repr(row)
            raise error(
                f"expected {columns} numbers (one per joint: {', '.join(joint_names)}), "
                f"found {found}",
                i,
            )
        for j, item in enumerate(row):
            try:
                out[i, j] = parse_number(item)
            except ExpressionError as exc:
                raise error(str(exc), i, j) from None
    return out


def _vector(
    document: YamlDocument, where: FieldPath, value: Any, joint_names: tuple[str, ...]
) -> FloatArray:
    """A list of one number per joint (rad) at ``where``, shape (n,)."""
    n = len(joint_names)
    if not isinstance(value, list) or len(value) != n:
        found = f"{len(value)} numbers" if isinstance(value, list) else repr(value)
        raise InputError(
            f"expected {n} numbers (one per joint: {', '.join(joint_names)}), found {found}",
            file=document.path,
            line=document.line_of(where),
            field=format_field(where),
        )
    out = np.empty(n)
    for j, item in enumerate(value):
        try:
            out[j] = parse_number(item)
        except ExpressionError as exc:
            path = (*where, j)
            raise InputError(
                str(exc), file=document.path, line=document.line_of(path), field=format_field(path)
            ) from None
    return out


def load_knots(path: Path, problem: Problem) -> FloatArray:
    """The decision vector, shape (D,), of a knot file for ``problem``.

    Raises:
        InputError: a missing or malformed file, or knots of the wrong shape for the problem.
    """
    document = read_yaml_mapping(Path(path), what="knots file", allow_large_json=True)
    prefix: FieldPath = ()
    data = document.data
    if "knots" in data and isinstance(data["knots"], dict):
        prefix = ("knots",)  # a previous result.json
        data = data["knots"]
    allowed = {"q", "v", "time", "goal_q"} if prefix else {"q", "v", "goal_q"}
    unknown = sorted(str(k) for k in data if k not in allowed)
    if unknown:
        where: FieldPath = (*prefix, unknown[0])
        raise InputError(
            f"unknown key {unknown[0]!r} (expected 'q' and 'v')",
            file=document.path,
            line=document.line_of(where),
            field=format_field(where),
        )
    m, n = problem.spline.n_knots, problem.spline.n_joints
    names = problem.joint_names
    q = _matrix(document, prefix, "q", m, n, names)
    v = _matrix(document, prefix, "v", m, n, names)
    # an end-effector goal's final positions: the file's ``goal_q``, else the initial guess
    goal = []
    if problem.spline.free_goal:
        goal = [problem.spline.goal.q]
        if "goal_q" in data:
            goal = [_vector(document, (*prefix, "goal_q"), data["goal_q"], names)]
    return np.concatenate([q.ravel(), v.ravel(), *goal])
