"""What a solve with the ``time`` objective returns (`jerkplan.planning.time_objective`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from jerkplan.planning.outcome import SolveOutcome
from jerkplan.planning.shortest_motion import ShortestMotion
from jerkplan.problem.model import FloatArray, Problem


@dataclass(frozen=True)
class TimedResult:
    """What a solve with the time objective found.

    Attributes:
        problem: the problem at the written motion's durations (fixed; jerk objective).
        x: the written knots, shape (D,).
        outcome: the last solve at those durations (the tie-breaker), or for a front the
            front (``outcome.front``) with its knee as ``x``.
        extra: result.json's added keys.
        shortest: the shortest-motion search (the front's first point comes from it).
    """

    problem: Problem
    x: FloatArray
    outcome: SolveOutcome
    extra: dict[str, Any]
    shortest: ShortestMotion
