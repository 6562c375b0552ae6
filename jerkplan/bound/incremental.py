"""One linear programme held in a HiGHS model, grown by rows and re-solved from its basis.

A cutting-plane loop solves a sequence of LPs that differ only by the rows added since the
last solve. `IncrementalLP` keeps the model between them: `add_rows` appends rows, `solve`
runs HiGHS's dual simplex from the previous optimal basis (the new rows enter as basic
slacks, so the old basis stays dual feasible and a re-solve takes a few pivots), instead of
building and solving each LP from nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import highspy
import numpy as np

try:  # the bare solver: highspy.Highs adds Python log callbacks and prints a banner
    from highspy._core import _Highs as _Solver
except ImportError:  # another highspy layout: the public class (it prints the HiGHS banner)
    from highspy import Highs as _Solver

from jerkplan.problem.model import FloatArray

FEASIBILITY_TOLERANCE = 1e-10
"""HiGHS's primal and dual feasibility tolerances (on rows scaled to a largest entry of 1)."""

LPStatus = Literal["optimal", "infeasible", "failed"]


@dataclass(frozen=True)
class LPResult:
    """Outcome of one solve.

    Attributes:
        status: "optimal", "infeasible" (no point meets the rows and bounds), or "failed".
        x: shape (N,), the minimiser (None unless optimal).
        value: its objective ``cost @ x`` (None unless optimal).
        message: HiGHS's model status, for a person.
    """

    status: LPStatus
    x: FloatArray | None
    value: float | None
    message: str


class IncrementalLP:
    """``min cost @ z`` subject to ``A z <= b`` and ``lower <= z <= upper``, rows added over time.

    Attributes:
        cost, lower, upper: shape (N,) each, as given.
        rows, rhs: every row added so far, shapes (M, N) and (M,), in the order added (what
            a cold solve of the same LP would be given).
    """

    def __init__(
        self, cost: FloatArray, lower: FloatArray, upper: FloatArray, primal: bool = False
    ) -> None:
        """Args: cost, lower, upper: shape (N,) each; bounds may be infinite. ``primal``:
        re-solve by the primal simplex (for a sequence of costs on fixed rows, where the last
        basis stays primal feasible), else by the dual (for rows added)."""
        self.cost = np.asarray(cost, dtype=np.float64)
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self._n = int(cost.size)
        self._highs = _Solver()
        options: dict[str, bool | int | float | str] = {
            "output_flag": False,
            "primal_feasibility_tolerance": FEASIBILITY_TOLERANCE,
            "dual_feasibility_tolerance": FEASIBILITY_TOLERANCE,
            # the models are small and dense: presolve costs more than the simplex saves
            "presolve": "off",
            "threads": 1,
        }
        if primal:
            options["simplex_strategy"] = 4  # HiGHS's primal simplex
        for name, value in options.items():
            self._highs.setOptionValue(name, value)
        self._highs.addVars(self._n, self.lower, self.upper)
        self._highs.changeColsCost(self._n, np.arange(self._n, dtype=np.int32), self.cost)
        self._rows: list[FloatArray] = []
        self._rhs: list[FloatArray] = []

    @property
    def rows(self) -> FloatArray:
        """Every row added, (M, N)."""
        return np.concatenate(self._rows) if self._rows else np.zeros((0, self._n))

    @property
    def rhs(self) -> FloatArray:
        """Their right-hand sides, (M,)."""
        return np.concatenate(self._rhs) if self._rhs else np.zeros(0)

    @property
    def n_rows(self) -> int:
        """M, as HiGHS counts it."""
        return int(self._highs.getNumRow())

    def add_rows(self, A: FloatArray, b: FloatArray) -> None:
        """Append the rows ``A z <= b``: A (R, N), b (R,); zero entries are not stored."""
        if A.shape[0] == 0:
            return
        A = np.asarray(A, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        row, column = np.nonzero(A)
        starts = np.searchsorted(row, np.arange(A.shape[0])).astype(np.int32)
        self._highs.addRows(
            A.shape[0],
            np.full(A.shape[0], -np.inf),
            b,
            row.size,
            starts,
            column.astype(np.int32),
            A[row, column],
        )
        self._rows.append(A)
        self._rhs.append(b)

    def change_cost(self, cost: FloatArray) -> None:
        """Replace the objective, shape (N,); the next solve starts from the last basis."""
        self.cost = np.asarray(cost, dtype=np.float64)
        self._highs.changeColsCost(self._n, np.arange(self._n, dtype=np.int32), self.cost)

    def solve(self) -> LPResult:
        """Solve from the last basis (the first call: from the slack basis)."""
        self._highs.run()
        status = self._highs.getModelStatus()
        message = self._highs.modelStatusToString(status)
        if status == highspy.HighsModelStatus.kOptimal:
            x = np.asarray(self._highs.getSolution().col_value, dtype=np.float64)
            value = float(self._highs.getInfo().objective_function_value)
            return LPResult("optimal", x, value, message)
        if status in (
            highspy.HighsModelStatus.kInfeasible,
            highspy.HighsModelStatus.kUnboundedOrInfeasible,
        ):
            return LPResult("infeasible", None, None, message)
        return LPResult("failed", None, None, message)
