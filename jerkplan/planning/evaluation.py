"""``evaluate`` of a problem whose durations are searched (the ``time`` objective): the
result.json keys that say at which durations the knots were judged.

A solve with the ``time`` objective writes its motion at the durations it found (its
result.json's ``config.task.durations``); judging those knots at the problem's nominal
durations would judge another trajectory. ``evaluate`` judges them at their own durations
(`jerkplan.planning.durations.at_durations`), so that evaluating a solve's output reproduces
its objective and margins, and `time_keys` gives the ``objective`` (the total, s) and the
``time`` block, as the solve's result.json has them.
"""

from __future__ import annotations

from typing import Any

from jerkplan.problem.free_durations import TIME_OBJECTIVE
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values


def searches_time(problem: Problem) -> bool:
    """Whether a solve of ``problem`` searches the durations (the ``time`` objective); a
    problem with free durations but a jerk objective alone is solved at its nominal ones."""
    return problem.free_durations is not None and TIME_OBJECTIVE in problem.objectives


def time_keys(fixed: Problem, x: FloatArray) -> dict[str, Any]:
    """result.json's ``objective`` (``time``, the total in s) and ``time`` block of knots
    ``x`` (D,) judged at the fixed durations of ``fixed`` (a problem with free durations
    at the knots' own, `at_durations`)."""
    free = fixed.free_durations
    assert free is not None
    durations = fixed.spline.durations
    total = float(durations.sum())
    jerk = float(objective_values(fixed.spline, x[None, :], fixed.objective)[0])
    block = {
        "total": total,
        "durations": durations.tolist(),
        "split": free.split,
        "fractions": (durations / total).tolist(),
        "tie_breaker": {"kind": fixed.objective, "value": jerk},
        "source": "knots",
        "meaning": "the durations the evaluated knots were planned at (read with them), "
        "not searched",
    }
    return {"objective": {"kind": TIME_OBJECTIVE, "value": total}, "time": block}
