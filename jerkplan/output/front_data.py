"""One Pareto front as its figures see it: the front CSV's arrays and the picked point's result.

Two ways in, one object out, as for one trajectory (:mod:`jerkplan.output.result_data`):
:func:`front_data` builds it from what a front solve holds in memory, and
:func:`jerkplan.output.front_reader.read_front_result` from the files
(``<stem>-front.csv``, ``<stem>.csv``, ``<stem>.json``). The figures read nothing else.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from jerkplan.errors import InputError
from jerkplan.output.result_data import FloatArray, ResultData
from jerkplan.output.result_schema import ResultFile


class _Block(BaseModel):
    model_config = ConfigDict(strict=True, allow_inf_nan=False, extra="ignore", frozen=True)


class FrontEnd(_Block):
    """The best point of the front in one objective."""

    point: int = Field(ge=0)
    values: list[float]


class FrontBlock(_Block):
    """What the figures use of result.json's ``front`` block (the other keys are ignored).

    Attributes:
        objectives, units: (M,) the objective kinds and their SI units.
        file: the front CSV's name; size: its number of points F.
        feasible: whether the points meet every limit (else one least-violating point).
        knee: the knee's row; ends: objective kind -> its best row and that row's values.
        jerk_objective: the problem's jerk objective; jerk_lower_bound, jerk_optimum: its LP
            bound and its LP-certified optimum (None when unknown).
        polished_jerk_end: the jerk end was polished (then it stands for the optimum).
        problem: the problem file's name (None in files written before it was recorded).
    """

    objectives: list[str] = Field(min_length=1)
    units: list[str]
    file: str
    size: int = Field(ge=1)
    feasible: bool
    knee: int = Field(ge=0)
    ends: dict[str, FrontEnd]
    jerk_objective: str
    jerk_lower_bound: float | None = None
    jerk_optimum: float | None = None
    polished_jerk_end: bool = False
    problem: str | None = None


def front_block(document: ResultFile, json_path: Path) -> FrontBlock:
    """The ``front`` block of a result.json, validated.

    Raises:
        InputError: no front block (``field="front"``), or a key missing or of the wrong type
            (``field`` = its dotted path, ``front.knee``).
    """
    if document.front is None:
        raise InputError(
            "no front block: not the result of a front solve (its knee or a picked point)",
            file=json_path,
            field="front",
        )
    try:
        block = FrontBlock.model_validate(document.front)
    except ValidationError as exc:
        first = exc.errors(include_url=False)[0]
        where = ".".join(str(part) for part in ("front", *first["loc"]))
        if first["type"] == "missing":
            message = "missing: a front block always has this key"
        else:
            message = f"{first['msg']}, found {first.get('input')!r:.40}"
        raise InputError(message, file=json_path, field=where) from None
    if len(block.units) != len(block.objectives):
        raise InputError(
            f"expected one unit per objective ({len(block.objectives)}), found {len(block.units)}",
            file=json_path,
            field="front.units",
        )
    return block


@dataclass(frozen=True)
class FrontData:
    """A Pareto front of F points in M objectives, with D = 2 m n knot values a point (and n
    final positions more for an end-effector goal, ``goal_q_<j>``).

    Attributes:
        csv_path: the front CSV (read, or written): ``<stem>-front.csv``.
        kinds: shape (M,), the objective kinds, the CSV's columns in order.
        objectives: shape (F, M), each point's objective values in their SI units.
        violation: shape (F,), each point's total normalised violation (0 on a feasible front).
        knots: shape (F, D), each point's decision vector (``q1_<j>`` .. ``vm_<j>``, then
            ``goal_q_<j>`` for an end-effector goal).
        roles: shape (F,), ``knee``, ``end:<kind>`` (``;``-joined) or empty.
        pick: the picked point's result (its CSV's columns and its result.json).
        block: the ``front`` block of ``pick``'s result.json.
    """

    csv_path: Path
    kinds: tuple[str, ...]
    objectives: FloatArray
    violation: FloatArray
    knots: FloatArray
    roles: tuple[str, ...]
    pick: ResultData
    block: FrontBlock

    @property
    def size(self) -> int:
        """Number of points F."""
        return int(self.objectives.shape[0])

    def end(self, kind: str) -> int:
        """The row of the point best in objective ``kind``."""
        return self.block.ends[kind].point

    @property
    def problem_name(self) -> str:
        """The problem file's name, else (older files) the front CSV's."""
        return self.block.problem or self.csv_path.name


def front_data(
    csv_path: Path,
    kinds: Sequence[str],
    objectives: FloatArray,
    violation: FloatArray,
    knots: FloatArray,
    roles: Sequence[str],
    pick: ResultData,
) -> FrontData:
    """The front a solve holds in memory, the same object ``read_front_result`` gives for its
    files (the front CSV holds every number to its last bit, ``repr``).

    Args:
        csv_path: the front CSV written.
        kinds: (M,); objectives: (F, M); violation: (F,); knots: (F, D); roles: (F,).
        pick: the picked point's in-memory result (:attr:`WrittenResult.result`).

    Raises:
        InputError: ``pick`` has no result.json with a valid front block.
    """
    document = pick.document
    json_path = pick.csv_path.with_suffix(".json")
    if document is None:
        raise InputError("no result.json: a front needs its picked point's", file=json_path)
    return FrontData(
        csv_path=Path(csv_path),
        kinds=tuple(kinds),
        objectives=np.asarray(objectives, dtype=np.float64).reshape(len(roles), len(kinds)),
        violation=np.asarray(violation, dtype=np.float64).reshape(len(roles)),
        knots=np.asarray(knots, dtype=np.float64).reshape(len(roles), -1),
        roles=tuple(roles),
        pick=pick,
        block=front_block(document, json_path),
    )
