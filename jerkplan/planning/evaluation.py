"""``evaluate`` of a problem whose durations are searched (the ``time`` objective): at which
durations the knots were judged, as a typed record.

A solve with the ``time`` objective writes its motion at the durations it found (its
result.json's ``config.task.durations``); judging those knots at the problem's nominal
durations would judge another trajectory. ``evaluate`` judges them at their own durations
(`jerkplan.planning.durations.at_durations`), so that evaluating a solve's output reproduces
its objective and margins; `knot_time` records those durations and the jerk objective there,
which `jerkplan.output.time_parts.evaluated_time` turns into result.json's ``time`` block
(`jerkplan.output.result_schema.EvaluatedTime`; the ``objective`` is the total, s).
"""

from __future__ import annotations

from dataclasses import dataclass

from jerkplan.planning.timed import Split
from jerkplan.problem.free_durations import TIME_OBJECTIVE
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values


def searches_time(problem: Problem) -> bool:
    """Whether a solve of ``problem`` searches the durations (the ``time`` objective); a
    problem with free durations but a jerk objective alone is solved at its nominal ones."""
    return problem.free_durations is not None and TIME_OBJECTIVE in problem.objectives


@dataclass(frozen=True)
class KnotTime:
    """The durations an evaluated knot set was judged at (those it was planned at).

    Attributes:
        durations: the m+1 durations, s.
        split: the problem's split (``even``, ``given`` or ``free``).
        jerk_kind: the problem's jerk objective kind.
        jerk: its value at the knots, at ``durations``.
    """

    durations: FloatArray
    split: Split
    jerk_kind: str
    jerk: float

    @property
    def total(self) -> float:
        """The total duration, s (the ``time`` objective's value)."""
        return float(self.durations.sum())

    @property
    def fractions(self) -> FloatArray:
        """The durations over their total, (m+1,)."""
        return self.durations / self.total


def knot_time(fixed: Problem, x: FloatArray) -> KnotTime:
    """The `KnotTime` of knots ``x`` (D,) judged at the fixed durations of ``fixed`` (a
    problem with free durations at the knots' own, `at_durations`)."""
    free = fixed.free_durations
    assert free is not None
    jerk = float(objective_values(fixed.spline, x[None, :], fixed.objective)[0])
    return KnotTime(fixed.spline.durations.copy(), free.split, fixed.objective, jerk)
