"""The programme's rows: every affine limit on the grid, as ``A x <= b`` in the knots.

Each affine limit of `jerkplan.limits` (q, v, a, jerk) gives its rows at the grid samples
(`Limit.affine_rows`, `KnotSpline.sample_times`, both ends of every segment). Rows no ``x``
moves (a sample fixed by the start or goal state) are dropped, and noted when they are
broken. `scaled` and `LINPROG_OPTIONS` are how every one-off HiGHS solve of them is posed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.limits import LimitSet
from jerkplan.problem.model import FloatArray
from jerkplan.trajectory.spline import KnotSpline

FIRST_SAMPLES = 8
"""An LP solve starts from the rows of about this many samples per segment (and its ends);
the other grid rows enter when a solution breaks them."""

LINPROG_OPTIONS: dict[str, float | bool] = {
    "primal_feasibility_tolerance": 1e-10,
    "dual_feasibility_tolerance": 1e-10,
    "presolve": True,
}
"""Options of a one-off `scipy.optimize.linprog` (HiGHS) solve over scaled rows."""


def scaled(A: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Rows divided by their largest coefficient magnitude (rows of zeros left alone).

    Args:
        A: shape (R, N); b: shape (R,).

    Returns:
        the scaled ``A`` (R, N) and ``b`` (R,): the same half-spaces.
    """
    scale = np.abs(A).max(axis=1)
    scale = np.where(scale > 0.0, scale, 1.0)
    return A / scale[:, None], b / scale


@dataclass(frozen=True)
class LimitRows:
    """The rows of every affine limit of one problem (`LimitSet.affine`) on its grid.

    Attributes:
        families: the kinds of the affine limits that are set, in `LIMIT_KINDS` order.
        A, b: the rows ``A @ x <= b``, shape (R, D), (R,), in the units of each limit (rad,
            rad/s, rad/s^2, rad/s^3), from `Limit.affine_rows`, less those no ``x`` moves.
        family: shape (R,), index into ``families`` of each row.
        first: shape (R,), the rows an LP solve starts from: every few samples
            (`FIRST_SAMPLES` per segment) and the segment ends.
        constant_violation: kinds whose limit is broken by a sample that does not depend on
            ``x`` at all (the start or goal state itself), in ``families`` order.
    """

    families: tuple[str, ...]
    A: FloatArray
    b: FloatArray
    family: NDArray[np.int64]
    first: NDArray[np.bool_]
    constant_violation: tuple[str, ...]


def limit_rows(limit_set: LimitSet, spline: KnotSpline) -> LimitRows:
    """The rows of every affine limit of ``limit_set`` on ``spline``'s grid (`LimitRows`)."""
    rows: list[FloatArray] = []
    rhs: list[FloatArray] = []
    family: list[FloatArray] = []
    broken: list[str] = []
    position: list[NDArray[np.int64]] = []
    for index, limit in enumerate(limit_set.affine):
        A, b = limit.affine_rows(spline)
        constant = ~np.any(A != 0.0, axis=1)
        sides = A.shape[0] // (spline.n_segments * spline.samples_per_segment)
        sample = np.arange(A.shape[0]) // max(sides, 1)  # rows are sample-major
        position.append((sample % spline.samples_per_segment)[~constant])
        # a sample fixed by the start or goal state: met or broken whatever x is
        if np.any(constant & (b < -1e-9 * np.maximum(1.0, np.abs(b)))):
            broken.append(limit.kind)
        rows.append(A[~constant])
        rhs.append(b[~constant])
        family.append(np.full(int((~constant).sum()), index))
    # the rows an LP solve starts from: every few samples and segment ends
    last = spline.samples_per_segment - 1
    stride = max(1, last // FIRST_SAMPLES)
    at = np.concatenate(position) if position else np.zeros(0, dtype=np.int64)
    return LimitRows(
        families=tuple(limit.kind for limit in limit_set.affine),
        A=np.concatenate(rows) if rows else np.zeros((0, spline.dimension)),
        b=np.concatenate(rhs) if rhs else np.zeros(0),
        family=np.concatenate(family).astype(np.int64) if family else np.zeros(0, dtype=np.int64),
        first=(at % stride == 0) | (at == last),
        constant_violation=tuple(broken),
    )
