"""The JSON summary of interfaces.md, beside the CSV with the same stem."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from jerkplan import __version__
from jerkplan.planning.report import TrajectoryReport
from jerkplan.problem.model import Problem
from jerkplan.trajectory.baseline import BASELINE_DESCRIPTION

Status = Literal["feasible", "infeasible", "interrupted"]


@dataclass(frozen=True)
class RunInfo:
    """What the command that produced a result adds to it.

    Attributes:
        command: ``solve``, ``evaluate`` or ``bound``.
        status: the result's status.
        ga: the ``ga`` block (seed, population, ..., history), or None without a search.
        lower_bound: the certified kinematic lower bound, or None when unknown.
        certified: whether the result is proved globally optimal.
        extra: further top-level keys (e.g. ``polish``).
        wall_time_s: seconds the command took.
    """

    command: str
    status: Status
    wall_time_s: float
    ga: dict[str, Any] | None = None
    lower_bound: float | None = None
    certified: bool = False
    extra: dict[str, Any] = field(default_factory=dict)


def _versions() -> dict[str, str]:
    import pinocchio

    return {"jerkplan": __version__, "pinocchio": pinocchio.__version__, "numpy": np.__version__}


def _finite(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def build_summary(problem: Problem, report: TrajectoryReport, run: RunInfo) -> dict[str, Any]:
    """The summary dictionary (JSON-ready: no NaN or inf, only None)."""
    spline = problem.spline
    m, n = spline.n_knots, spline.n_joints
    knots = report.x.reshape(2, m, n)
    minimum, maximum = report.extremes.overall()
    limits: dict[str, Any] = {}
    for limit in report.limits:
        limits[limit.kind] = {
            "worst_margin": _finite(limit.worst_margin),
            "violated": limit.violated,
            "violation": limit.violation,
            "unit": limit.unit,
        }
    exact = {
        name: {"min": minimum[order].tolist(), "max": maximum[order].tolist()}
        for order, name in enumerate(("q", "v", "a"))
    }
    gap = None
    if run.lower_bound is not None and run.lower_bound > 0:
        gap = (report.objective - run.lower_bound) / run.lower_bound
    summary: dict[str, Any] = {
        "status": run.status,
        "command": run.command,
        "objective": {"kind": problem.objective, "value": report.objective},
        "knots": {
            "time": spline.knot_times[1:-1].tolist(),
            "q": knots[0].tolist(),
            "v": knots[1].tolist(),
        },
        "limits": limits,
        "exact_extremes": exact,
        "baseline": {
            "objective": report.baseline_objective,
            "description": BASELINE_DESCRIPTION,
        },
        "lower_bound": run.lower_bound,
        "gap": gap,
        "certified": run.certified,
        "ga": run.ga,
        "robot": {"name": problem.robot.name, "joint_names": list(problem.joint_names)},
        "config": problem.config,
        "versions": _versions(),
        "wall_time_s": run.wall_time_s,
    }
    summary.update(run.extra)
    return summary


def summary_json(summary: dict[str, Any]) -> bytes:
    """Serialise a summary; refuses NaN and inf so that every reader can parse it."""
    return (json.dumps(summary, indent=2, allow_nan=False) + "\n").encode("utf-8")
