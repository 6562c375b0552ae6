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

from jerkplan.errors import InputError
from jerkplan.output.result_data import FloatArray, ResultData
from jerkplan.output.result_schema import FrontInfo, ResultFile


def front_block(document: ResultFile, json_path: Path) -> FrontInfo:
    """The ``front`` block of a result.json (its keys validated with the file's).

    Raises:
        InputError: no front block (``field="front"``), or not one unit per objective.
    """
    if document.front is None:
        raise InputError(
            "no front block: not the result of a front solve (its knee or a picked point)",
            file=json_path,
            field="front",
        )
    block = document.front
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
    block: FrontInfo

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
