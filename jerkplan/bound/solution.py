"""The outcome of one solve of the kinematic programme (`jerkplan.bound.program`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from jerkplan.problem.model import FloatArray

BoundStatus = Literal["optimal", "infeasible", "unsupported"]
"""How a solve of the kinematic programme, and so the bound (`jerkplan.bound.lp`), ended."""


@dataclass(frozen=True)
class ProgramSolution:
    """Outcome of one convex solve.

    Attributes:
        status: "optimal", "infeasible", or "unsupported" (solver failure or no QP solver).
        x: shape (D,), the minimiser, or None.
        value: the certified lower bound of the programme (objective unit), or None; with
            "unsupported", a valid bound whose knots do not attain it, when one is known.
        objective: exact objective of ``x`` (`objective_values`), or None.
        message: what happened, for a person.
    """

    status: BoundStatus
    x: FloatArray | None
    value: float | None
    objective: float | None
    message: str
