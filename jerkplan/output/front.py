"""A Pareto front on disk: ``<stem>-front.csv``, its figure, and its knee as the usual result.

``<stem>-front.csv`` (beside the trajectory CSV ``<stem>.csv`` given by ``-o``) has a header
row, then one row per feasible non-dominated point, sorted by the first objective:

- ``point``: the row's index, 0.., the number ``evaluate --front ... --pick K`` takes;
- ``role``: ``knee``, ``end:<objective>`` (best in that objective; ``;``-joined when a
  point has several roles), or empty;
- ``<objective>``: one column per objective kind, in its SI unit
  (``jerkplan.planning.objectives.UNITS``);
- ``violation``: total normalised violation (0 on a feasible front);
- ``q<k>_<j>``, ``v<k>_<j>``: the knots, position and velocity of joint ``<j>`` at
  inter-knot ``k`` = 1..m;
- ``goal_q_<j>``: with an end-effector goal only, the final position of joint ``<j>`` the
  point reaches the target with (the last n decision entries; a joint goal's file has none).

When no point met every limit, the file holds one row, the least-violating point.
The knee (:func:`jerkplan.ga.pareto.knee_index`) is written as ``<stem>.csv`` and
``<stem>.json`` exactly as ``solve`` writes a single-objective result, with a ``front`` block.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from jerkplan.errors import InputError
from jerkplan.output.atomic import write_files_atomically
from jerkplan.output.result_parts import front_parts, ga_block
from jerkplan.output.result_reader import MAX_CSV_BYTES
from jerkplan.output.writer import WrittenResult, write_trajectory
from jerkplan.planning.outcome import Front, SolveOutcome
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.problem.yaml_source import read_input_text


def front_csv_path(csv_path: Path) -> Path:
    """``<stem>-front.csv`` beside the trajectory CSV ``<stem>.csv``."""
    csv_path = Path(csv_path)
    return csv_path.with_name(f"{csv_path.stem}-front.csv")


def knot_columns(joint_names: Sequence[str], n_knots: int) -> list[str]:
    """``q1_<j>`` .. ``qm_<j>`` then ``v1_<j>`` .. ``vm_<j>``: the decision vector's layout."""
    return [
        f"{kind}{k}_{joint}"
        for kind in ("q", "v")
        for k in range(1, n_knots + 1)
        for joint in joint_names
    ]


def goal_columns(joint_names: Sequence[str]) -> list[str]:
    """``goal_q_<j>``: an end-effector goal's final positions, the decision vector's last n."""
    return [f"goal_q_{joint}" for joint in joint_names]


def point_columns(joint_names: Sequence[str], n_knots: int, free_goal: bool) -> list[str]:
    """The decision vector's columns: the knots, then the final positions of a free goal."""
    goal = goal_columns(joint_names) if free_goal else []
    return [*knot_columns(joint_names, n_knots), *goal]


def roles(front: Front) -> list[str]:
    """The ``role`` column: knee and ends, per row."""
    labels: list[list[str]] = [[] for _ in range(front.x.shape[0])]
    if front.feasible:
        labels[front.knee].append("knee")
        for kind, row in front.ends().items():
            labels[row].append(f"end:{kind}")
    return [";".join(parts) for parts in labels]


def front_csv_bytes(problem: Problem, front: Front) -> bytes:
    """The front CSV's content; see the module docstring."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    knots = point_columns(problem.joint_names, problem.spline.n_knots, problem.spline.free_goal)
    writer.writerow(["point", "role", *front.kinds, "violation", *knots])
    for i, (role, values, violation, x) in enumerate(
        zip(roles(front), front.objectives, front.violation, front.x, strict=True)
    ):
        writer.writerow(
            [
                i,
                role,
                *(repr(float(v)) for v in values),
                repr(float(violation)),
                *(repr(float(v)) for v in x),
            ]
        )
    return buffer.getvalue().encode()


def write_front(
    problem: Problem,
    outcome: SolveOutcome,
    csv_path: Path,
    *,
    started: float,
    pick: int | None = None,
) -> WrittenResult:
    """Write the front CSV and the picked point (default: the knee) as ``csv_path`` + JSON;
    the result's ``front_csv`` names the front CSV. ``outcome.front`` must be set."""
    front = outcome.front
    assert front is not None, "write_front needs a front"
    csv_path = Path(csv_path)
    row = front.knee if pick is None else pick
    front_file = front_csv_path(csv_path)
    write_files_atomically([(front_file, front_csv_bytes(problem, front))])
    lower = outcome.bound.value if outcome.bound.x is not None else None
    written = write_trajectory(
        problem,
        front.x[row],
        csv_path,
        command="solve",
        started=started,
        interrupted=outcome.interrupted,
        ga=ga_block(outcome),
        lower_bound=lower,
        certified=False,
        parts=front_parts(problem, outcome, row, front_file),
    )
    return replace(written, front_csv=front_file)


@dataclass(frozen=True)
class FrontTable:
    """A front CSV read back: objective kinds (M,), values (F, M), knots (F, D), roles (F,);
    D = 2 m n, plus n final positions for an end-effector goal."""

    kinds: tuple[str, ...]
    objectives: FloatArray
    knots: FloatArray
    roles: tuple[str, ...]


def read_front(path: Path, problem: Problem) -> FrontTable:
    """Read a front CSV for ``problem``; a mismatch is an InputError naming file and column."""
    path = Path(path)
    text = read_input_text(path, "front file", MAX_CSV_BYTES)
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or not rows[0]:
        raise InputError("expected a header row, found an empty file", file=path)
    header, body = rows[0], rows[1:]
    free_goal = problem.spline.free_goal
    needed = point_columns(problem.joint_names, problem.spline.n_knots, free_goal)
    missing = [c for c in ("point", "role", "violation", *needed) if c not in header]
    if missing and free_goal and missing[0].startswith("goal_q_"):
        raise InputError(
            "expected the final positions of a front of this end-effector goal (goal_q_<j>, "
            "written since fronts take end-effector goals), not found",
            file=path,
            field=missing[0],
        )
    if missing:
        raise InputError(
            f"expected the column of a front of this problem ({len(needed)} knot columns for "
            f"joints {', '.join(problem.joint_names)} and {problem.spline.n_knots} knots), "
            "not found",
            file=path,
            field=missing[0],
        )
    first, last = header.index("role") + 1, header.index("violation")
    kinds = tuple(header[first:last])
    knot_index = [header.index(c) for c in needed]
    values, knots, labels = [], [], []
    for line, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise InputError(
                f"expected {len(header)} values, found {len(row)}", file=path, line=line
            )
        try:
            values.append([float(v) for v in row[first:last]])
            knots.append([float(row[i]) for i in knot_index])
        except ValueError:
            raise InputError("expected numbers", file=path, line=line) from None
        if not all(math.isfinite(v) for v in knots[-1]):
            column = needed[next(k for k, v in enumerate(knots[-1]) if not math.isfinite(v))]
            raise InputError("expected a finite knot value", file=path, line=line, field=column)
        labels.append(row[header.index("role")])
    if not body:
        raise InputError("expected at least one point, found none", file=path)
    return FrontTable(
        kinds,
        np.array(values, dtype=np.float64).reshape(len(body), len(kinds)),
        np.array(knots, dtype=np.float64),
        tuple(labels),
    )


def pick_knots(path: Path, problem: Problem, pick: int) -> FloatArray:
    """The knots of point ``pick`` of a front CSV, shape (D,)."""
    table = read_front(path, problem)
    if not 0 <= pick < table.knots.shape[0]:
        raise InputError(
            f"expected a point 0..{table.knots.shape[0] - 1} of {path}, found {pick}",
            field="--pick",
        )
    return np.asarray(table.knots[pick])
