"""Read a Pareto front back for its figures: ``<stem>-front.csv`` and its picked point's files.

A front solve writes three files (docs/formats.md, "Fronts"): ``<stem>-front.csv`` (one row a
point: ``point``, ``role``, one column per objective, ``violation``, the knots ``q1_<j>`` ..
``vm_<j>``, an end-effector goal's final positions ``goal_q_<j>``), and the picked point (the
knee by default) as ``<stem>.csv`` and ``<stem>.json``, whose ``front`` block names the
objectives, the knee and the ends. :func:`read_front_result` reads the three and checks them
against each other once, so that the figures can trust them: a file that does not fit raises
:class:`~jerkplan.errors.InputError` naming the file, the line where it can, and the column or
the result.json field.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jerkplan.errors import InputError
from jerkplan.output.front import point_columns
from jerkplan.output.front_data import FrontData, front_block
from jerkplan.output.paths import summary_path
from jerkplan.output.result_data import FloatArray
from jerkplan.output.result_reader import read_result, read_table, to_numbers
from jerkplan.output.result_schema import FrontInfo

FRONT_SUFFIX = "-front"
"""A front CSV is ``<stem>-front.csv`` beside its picked point's ``<stem>.csv``."""

FRONT_HEADER = ("point", "role")
"""The first two columns of every front CSV, how ``jerkplan plot`` tells one from a result."""

__all__ = ["FRONT_HEADER", "FRONT_SUFFIX", "is_front_csv", "picked_csv", "read_front_result"]


def is_front_csv(path: Path) -> bool:
    """Whether ``path`` is a file whose first line starts with ``point,role`` (a front CSV).

    Reads only the first line of a regular file; anything else (a folder, a pipe, a file that
    cannot be read) is no front, and the result reader then says why.
    """
    if not Path(path).is_file():
        return False
    try:
        with Path(path).open(encoding="utf-8", errors="replace") as file:
            first = file.readline(4096)
    except OSError:
        return False
    cells = [cell.strip() for cell in first.split(",")]
    return tuple(cells[: len(FRONT_HEADER)]) == FRONT_HEADER


def picked_csv(front_csv: Path) -> Path:
    """``<stem>.csv``, the picked point's trajectory CSV beside ``<stem>-front.csv``.

    Raises:
        InputError: the name does not end in ``-front.csv``.
    """
    front_csv = Path(front_csv)
    stem = front_csv.stem
    if not stem.endswith(FRONT_SUFFIX) or stem == FRONT_SUFFIX:
        raise InputError(
            f"a front CSV is named <stem>{FRONT_SUFFIX}.csv, beside its picked point's "
            "<stem>.csv and <stem>.json; rename it to match them",
            file=front_csv,
        )
    return front_csv.with_name(stem.removesuffix(FRONT_SUFFIX) + ".csv")


def read_front_result(front_csv: Path) -> FrontData:
    """Read ``<stem>-front.csv``, ``<stem>.csv`` and ``<stem>.json`` as one front.

    Raises:
        InputError: a file is missing or unreadable; ``<stem>.json`` has no valid ``front``
            block (``field="front.<key>"``); the front CSV lacks a column of this front (its
            objectives, ``point``, ``role``, ``violation`` or a knot column of the JSON's
            joints and knots: ``field`` = the column), has a cell that is not a finite
            number (``line``, ``field``), points not numbered 0, 1, 2, ... (``field="point"``),
            or not the ``front.size`` points of the JSON; or the JSON's knee or an end is not
            one of its points.
    """
    front_csv = Path(front_csv)
    csv_path = picked_csv(front_csv)
    json_path = summary_path(csv_path)
    for path in (csv_path, json_path):
        if not path.is_file():
            raise InputError(
                f"no {path.name} beside it: the front's figures need its picked point's "
                f"{csv_path.name} and {json_path.name}",
                file=front_csv,
            )
    pick = read_result(csv_path)
    assert pick.document is not None  # the JSON is there, read_result has read it
    block = front_block(pick.document, json_path)
    free_goal = pick.document.knots.goal_q is not None  # an end-effector goal's front
    knots = point_columns(pick.document.joint_names, pick.document.config.task.knots, free_goal)
    numeric = ["point", *block.objectives, "violation", *knots]
    header, rows, lines = read_table(front_csv, "front CSV")
    index = _columns(front_csv, header, ["role", *numeric])
    if not rows:
        raise InputError("expected at least one point after the header", file=front_csv, line=1)
    for row, line in zip(rows, lines, strict=True):
        if len(row) != len(header):
            raise InputError(
                f"row has {len(row)} cells, the header has {len(header)} columns",
                file=front_csv,
                line=line,
            )
    table = to_numbers(
        front_csv, numeric, [[row[index[name]] for name in numeric] for row in rows], lines
    )
    _check_finite(front_csv, numeric, table, lines)
    _check_points(front_csv, table[:, 0], lines, block, json_path)
    m = len(block.objectives)
    return FrontData(
        csv_path=front_csv,
        kinds=tuple(block.objectives),
        objectives=np.ascontiguousarray(table[:, 1 : 1 + m]),
        violation=np.ascontiguousarray(table[:, 1 + m]),
        knots=np.ascontiguousarray(table[:, 2 + m :]),
        roles=tuple(row[index["role"]].strip() for row in rows),
        pick=pick,
        block=block,
    )


def _columns(path: Path, header: list[str], needed: list[str]) -> dict[str, int]:
    """Column name -> index for each of ``needed``; a missing or repeated one is an error."""
    index: dict[str, int] = {}
    for name in needed:
        count = header.count(name)
        if count == 0:
            raise InputError(
                "column missing: a front CSV of this result has point, role, its objectives, "
                "violation and the knots q1_<j> .. vm_<j> of its joints (and goal_q_<j> "
                "for an end-effector goal)",
                file=path,
                line=1,
                field=name,
            )
        if count > 1:
            raise InputError("column appears twice in the header", file=path, line=1, field=name)
        index[name] = header.index(name)
    return index


def _check_finite(path: Path, names: list[str], table: FloatArray, lines: list[int]) -> None:
    """Every cell a finite number (``nan`` is no objective value or knot)."""
    bad = np.argwhere(~np.isfinite(table))
    if bad.size:
        r, c = (int(i) for i in bad[0])
        raise InputError(
            f"expected a finite number, found {table[r, c]}", file=path, line=lines[r],
            field=names[c],
        )  # fmt: skip


def _check_points(
    path: Path, point: FloatArray, lines: list[int], block: FrontInfo, json_path: Path
) -> None:
    """Points numbered 0..F-1 in order, F = ``front.size``, the knee and the ends among them."""
    wrong = np.flatnonzero(point != np.arange(point.size))
    if wrong.size:
        i = int(wrong[0])
        raise InputError(
            f"expected point {i} (points are numbered 0, 1, 2, ... in order), found {point[i]:g}",
            file=path,
            line=lines[i],
            field="point",
        )
    if point.size != block.size:
        raise InputError(
            f"{point.size} points, but {json_path.name} says the front has {block.size} "
            "(front.size): are these the files of one solve?",
            file=path,
            field="point",
        )
    if block.feasible:
        for kind in block.objectives:
            if kind not in block.ends:
                raise InputError(
                    "missing: a feasible front has an end (its best point) per objective",
                    file=json_path,
                    field=f"front.ends.{kind}",
                )
    rows = [("front.knee", block.knee)]
    rows += [(f"front.ends.{kind}.point", end.point) for kind, end in block.ends.items()]
    for field, row in rows:
        if row >= point.size:
            raise InputError(
                f"expected a point 0..{point.size - 1} of {path.name}, found {row}",
                file=json_path,
                field=field,
            )
