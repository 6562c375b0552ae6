"""The JSON summary (result.json) of a judged trajectory, as a validated `ResultFile`."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from jerkplan.output.result_schema import (
    SCHEMA_VERSION,
    EvaluatedTime,
    GaBlock,
    ResultFile,
    Status,
)
from jerkplan.output.time_parts import evaluated_objective
from jerkplan.planning.report import LimitReport, TrajectoryReport
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.clearance import CATEGORIES
from jerkplan.trajectory.baseline import BASELINE_DESCRIPTION
from jerkplan.trajectory.spline import KnotSpline
from jerkplan.version import __version__

if TYPE_CHECKING:
    from jerkplan.output.result_parts import SolveParts

__all__ = ["RunInfo", "Status", "build_summary"]


@dataclass(frozen=True)
class RunInfo:
    """What the command that produced a result adds to it.

    Attributes:
        command: ``solve``, ``evaluate`` or ``bound``.
        status: the result's status.
        ga: the ``ga`` block (seed, population, ..., history), or None without a search.
        lower_bound: the certified kinematic lower bound, or None when unknown.
        certified: whether the result is proved globally optimal.
        parts: the keys a solve adds (`jerkplan.output.result_parts`), or None.
        evaluated_time: an evaluate's ``time`` block (knots of a problem with the time
            objective, judged at their own durations), or None; with it, the ``objective``
            is the time objective (the total, s).
        wall_time_s: seconds the command took.
    """

    command: str
    status: Status
    wall_time_s: float
    ga: GaBlock | None = None
    lower_bound: float | None = None
    certified: bool = False
    parts: SolveParts | None = None
    evaluated_time: EvaluatedTime | None = None


def _versions() -> dict[str, str]:
    import pinocchio

    return {"jerkplan": __version__, "pinocchio": pinocchio.__version__, "numpy": np.__version__}


def _finite(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _plain(value: Any) -> Any:
    """``value`` with numpy scalars and tuples made plain Python, for the strict models."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


def _goal_q(spline: KnotSpline, x: FloatArray) -> dict[str, Any]:
    """``goal_q``: a free goal's final joint positions (rad, (n,)), else nothing."""
    return {"goal_q": spline.goal_positions(x)[0].tolist()} if spline.free_goal else {}


def _channel(limit: LimitReport, channel: int) -> str:
    """A norm's channel is its kind; the clearance's, its category."""
    return CATEGORIES[channel] if limit.kind == "clearance" else limit.kind


def _pairs(limit: LimitReport) -> dict[str, Any]:
    """The clearance's closest pairs, for its limit entry (nothing for other limits)."""
    if not limit.pairs:
        return {}
    return {"pairs": [_plain(dataclasses.asdict(pair)) for pair in limit.pairs]}


def _peak(limit: LimitReport, problem: Problem) -> dict[str, Any] | None:
    """The ``peak`` block of one limit entry (where it comes closest, and how), or None."""
    worst = limit.worst
    if worst is None:
        return None
    joint = limit.kind in ("q", "v", "a", "tau", "jerk")
    attitude = limit.attitude
    return {
        "value": worst.value,
        "bound": worst.bound,
        "side": worst.side,
        "channel": problem.robot.joint_names[worst.channel]
        if joint
        else _channel(limit, worst.channel),
        "time": worst.time,
        "method": worst.method,
        "bracket": None if worst.bracket is None else list(worst.bracket),
        "margin_bound": None if worst.margin_bound is None else _finite(worst.margin_bound),
        "grid_margin": _finite(worst.grid_margin),
        "integrated_value": None if attitude is None else attitude.value,
        "error_estimate": None if attitude is None else attitude.error_estimate,
    }


def build_summary(problem: Problem, report: TrajectoryReport, run: RunInfo) -> ResultFile:
    """The validated summary of ``report`` (no NaN or inf anywhere: None instead).

    Raises:
        pydantic.ValidationError: the summary does not match its own schema (a bug).
    """
    spline = problem.spline
    knots = spline.knots(report.x)
    minimum, maximum = report.extremes.overall()
    limits: dict[str, Any] = {}
    for limit in report.limits:
        limits[limit.kind] = {
            "worst_margin": _finite(limit.worst_margin),
            "violated": limit.violated,
            "violation": limit.violation,
            "unit": limit.unit,
            "peak": _peak(limit, problem),
            **_pairs(limit),
        }
    exact = {
        name: {"min": minimum[order].tolist(), "max": maximum[order].tolist()}
        for order, name in enumerate(("q", "v", "a"))
    }
    gap = None
    if run.lower_bound is not None and run.lower_bound > 0:
        gap = (report.objective - run.lower_bound) / run.lower_bound
    summary: dict[str, Any] = {
        "schema_version": SCHEMA_VERSION,
        "status": run.status,
        "command": run.command,
        "objective": {"kind": problem.minimised, "value": report.objective},
        "knots": {
            "time": spline.knot_times[1:-1].tolist(),
            "q": knots[0].tolist(),
            "v": knots[1].tolist(),
            **_goal_q(spline, report.x),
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
        "robot": {"name": problem.robot.name, "joint_names": list(problem.joint_names)},
        "config": problem.config,
        "overrides": problem.overrides,
        "versions": _versions(),
        "wall_time_s": run.wall_time_s,
    }
    typed: dict[str, Any] = {"ga": run.ga}
    if run.parts is not None:
        for key, value in run.parts.fields().items():
            typed[key] = _plain(value) if isinstance(value, dict) else value
    elif run.evaluated_time is not None:
        typed["objective"] = evaluated_objective(run.evaluated_time)
        typed["time"] = run.evaluated_time
    return ResultFile.model_validate({**_plain(summary), **typed})
