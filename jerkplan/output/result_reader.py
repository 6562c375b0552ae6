"""Read a jerkplan result back: the trajectory CSV and, if present, the result.json beside it.

The reader is the inverse of the writer (:mod:`jerkplan.output.writer`) and the only way the
plots see a file. It validates what it reads once, so that the figures can trust it: a file
that is not a jerkplan result raises :class:`~jerkplan.errors.InputError` naming the file and
the line or field, and nothing is drawn.

The CSV's columns are those of :data:`jerkplan.output.columns.COLUMN_GROUPS`: the required
groups (``time``, ``segment``, ``q_<j>``, ``qd_<j>``, ``qdd_<j>``, ``jerk_<j>``) must be there,
an optional group is complete or absent, unknown extra columns are ignored. Every cell is a
number of magnitude at most :data:`~jerkplan.output.result_schema.MAX_MAGNITUDE`, or ``nan``
(not computed). The JSON is validated by :class:`~jerkplan.output.result_schema.ResultFile`.

Example::

    from jerkplan.output.result_reader import read_result

    result = read_result(Path("result.csv"))     # ResultData
    result.q                                     # (N, n) joint positions [rad]
    result.document.objective.value              # the validated result.json (or None)
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from jerkplan.errors import InputError
from jerkplan.output.columns import COLUMN_GROUPS, SEGMENT, TIME, ColumnGroup, joint_names_of
from jerkplan.output.paths import summary_path
from jerkplan.output.result_data import (
    JOINT_LIMIT_KINDS,
    FloatArray,
    JointLimits,
    ResultData,
    result_from_columns,
)
from jerkplan.output.result_schema import MAX_MAGNITUDE, ResultFile, parse_result_json
from jerkplan.problem.yaml_source import MAX_JSON_BYTES, read_input_text

MAX_CSV_BYTES = 256_000_000
"""Largest trajectory CSV read (the largest jerkplan writes, 102,000 samples of 7 joints, is
about 100 MB)."""

__all__ = [
    "JOINT_LIMIT_KINDS",
    "FloatArray",
    "JointLimits",
    "ResultData",
    "read_document",
    "read_result",
    "read_summary",
]


def read_result(csv_path: Path) -> ResultData:
    """Read a trajectory CSV and the result.json beside it (same stem, ``.json``), if any.

    Args:
        csv_path: the CSV written by ``jerkplan solve`` / ``evaluate`` / ``bound``.

    Returns:
        The validated result.

    Raises:
        InputError: the file is missing, empty, not text, lacks a required column or has an
            incomplete column group (``field`` = the missing column), a non-numeric,
            infinite or absurd cell or a ragged row (``line`` = the 1-based line in the
            file), a time or segment index that decreases; or the JSON beside it does not
            match :class:`ResultFile` or the CSV's joints.
    """
    csv_path = Path(csv_path)
    if csv_path.suffix.lower() == ".json" and csv_path.is_file():
        raise InputError(
            "a result.json: give the trajectory CSV beside it (same stem, .csv); the JSON is "
            "read from there",
            file=csv_path,
        )
    header, rows, lines = read_table(csv_path)
    columns = _parse_columns(csv_path, header)
    if not rows:
        raise InputError("no sample rows after the header", file=csv_path, line=1)
    table = to_numbers(csv_path, header, rows, lines)
    joints = joint_names_of(header)
    groups: dict[str, FloatArray | None] = {}
    for group in COLUMN_GROUPS:
        names = _group_columns(csv_path, columns, group, joints)
        if names is None:
            continue
        values = table[:, [columns[name] for name in names]]
        groups[group.key] = values[:, 0] if group.scalar else values
    time, segment = groups["time"], groups["segment"]
    assert time is not None and segment is not None
    _check_time_and_segment(csv_path, time, segment, lines)
    json_path = summary_path(csv_path)
    document = read_summary(json_path, joints)
    return result_from_columns(csv_path, json_path, joints, groups, document)


def read_document(json_path: Path) -> ResultFile:
    """Read and validate a result.json on its own.

    Raises:
        InputError: the file is missing or unreadable, or does not match :class:`ResultFile`.
    """
    json_path = Path(json_path)
    text = read_input_text(json_path, "result.json", MAX_JSON_BYTES)
    return parse_result_json(text, json_path)


def read_summary(json_path: Path, joint_names: Sequence[str]) -> ResultFile | None:
    """Read the JSON summary beside a CSV; None when there is no such file.

    Args:
        json_path: the ``result.json`` to read.
        joint_names: the n joints of the CSV, model order; the JSON's must be the same.

    Raises:
        InputError: see :func:`read_document`; or its joints are not the CSV's
            (``field="robot.joint_names"``).
    """
    json_path = Path(json_path)
    if not json_path.is_file():
        return None
    document = read_document(json_path)
    if document.joint_names != tuple(joint_names):
        raise InputError(
            f"joints {list(document.joint_names)} do not match the CSV's {list(joint_names)}: "
            "is this JSON from another result?",
            file=json_path,
            field="robot.joint_names",
        )
    return document


# --------------------------------------------------------------------------------------- CSV


def read_table(
    path: Path, what: str = "result CSV"
) -> tuple[list[str], list[list[str]], list[int]]:
    """Header, data rows and the 1-based file line of each row; blank lines are skipped.
    ``what`` names the file in messages ("result CSV", "front CSV")."""
    text = read_input_text(path, what, MAX_CSV_BYTES)
    if "\x00" in text:
        raise InputError(f"not a text file, expected a {what}", file=path)
    reader = csv.reader(text.splitlines())
    header: list[str] | None = None
    rows: list[list[str]] = []
    lines: list[int] = []
    try:
        for record in reader:
            if not record or all(not cell.strip() for cell in record):
                continue
            if header is None:
                header = [cell.strip() for cell in record]
            else:
                rows.append(record)
                lines.append(reader.line_num)
    except csv.Error as exc:
        raise InputError(f"not a CSV: {exc}", file=path, line=reader.line_num) from None
    if header is None:
        raise InputError("empty file, expected a header row and sample rows", file=path)
    return header, rows, lines


def _parse_columns(path: Path, header: list[str]) -> dict[str, int]:
    """Column name -> index; checks names are unique and the required ones are there."""
    columns: dict[str, int] = {}
    for index, name in enumerate(header):
        if not name:
            raise InputError(f"column {index + 1} has an empty name", file=path, line=1)
        if name in columns:
            raise InputError("column appears twice in the header", file=path, line=1, field=name)
        columns[name] = index
    for group in (TIME, SEGMENT):
        name = group.patterns[0]
        if name not in columns:
            shown = ", ".join(header[:4]) + (", ..." if len(header) > 4 else "")
            raise InputError(
                f"no '{name}' column: not a jerkplan result CSV (header: {shown})",
                file=path,
                line=1,
                field=name,
            )
    if not any(joint_names_of(header)) or "" in joint_names_of(header):
        raise InputError(
            "no joint position columns q_<joint>: not a jerkplan result CSV",
            file=path,
            line=1,
            field="q_<joint>",
        )
    return columns


def _group_columns(
    path: Path, columns: Mapping[str, int], group: ColumnGroup, joints: Sequence[str]
) -> tuple[str, ...] | None:
    """The group's columns when all are there, None when none is (optional groups only)."""
    names = group.columns(joints)
    have = [name in columns for name in names]
    if all(have):
        return names
    if not any(have) and not group.required:
        return None
    missing = next(name for name, h in zip(names, have, strict=True) if not h)
    if not any(have):
        raise InputError(
            f"no column {missing}: a jerkplan CSV has {', '.join(group.patterns)} for "
            f"every joint {list(joints)}",
            file=path,
            field=missing,
        )
    present = next(name for name, h in zip(names, have, strict=True) if h)
    raise InputError(
        f"column {missing} is missing while {present} is present "
        f"(expected all of {', '.join(names)})",
        file=path,
        field=missing,
    )


def to_numbers(
    path: Path, header: list[str], rows: list[list[str]], lines: list[int]
) -> FloatArray:
    """Shape (N, columns): every cell as a float; ``nan`` is "not computed", text and
    infinities and magnitudes beyond MAX_MAGNITUDE are errors."""
    width = len(header)
    table = np.empty((len(rows), width), dtype=np.float64)
    for r, (row, line) in enumerate(zip(rows, lines, strict=True)):
        if len(row) != width:
            raise InputError(
                f"row has {len(row)} cells, the header has {width} columns",
                file=path,
                line=line,
            )
        for c, cell in enumerate(row):
            try:
                table[r, c] = float(cell)
            except ValueError:
                raise InputError(
                    f"expected a number, found {cell.strip()[:40]!r}",
                    file=path,
                    line=line,
                    field=header[c],
                ) from None
    absurd = np.abs(table) > MAX_MAGNITUDE  # inf included; NaN compares False
    if absurd.any():
        r, c = (int(i[0]) for i in np.nonzero(absurd))
        raise InputError(
            f"expected a number of magnitude at most {MAX_MAGNITUDE:g}, found {table[r, c]:g}",
            file=path,
            line=lines[r],
            field=header[c],
        )
    return table


def _check_time_and_segment(
    path: Path, time: FloatArray, segment: FloatArray, lines: list[int]
) -> None:
    """Time finite and non-decreasing; segment a non-negative, non-decreasing integer."""
    for name, values in (("time", time), ("segment", segment)):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise InputError(
                f"expected a finite number, found {values[bad[0]]}",
                file=path,
                line=lines[bad[0]],
                field=name,
            )
    bad = np.flatnonzero((segment != np.round(segment)) | (segment < 0))
    if bad.size:
        raise InputError(
            f"expected a segment index 0, 1, 2, ..., found {segment[bad[0]]:g}",
            file=path,
            line=lines[bad[0]],
            field="segment",
        )
    for name, values, unit in (("time", time, " s"), ("segment", segment, "")):
        drop = np.flatnonzero(np.diff(values) < 0)
        if drop.size:
            i = int(drop[0]) + 1
            raise InputError(
                f"{name} decreases from {values[i - 1]:g}{unit} to {values[i]:g}{unit}; "
                "samples must be in time order",
                file=path,
                line=lines[i],
                field=name,
            )
