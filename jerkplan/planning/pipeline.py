"""The commands' work, without any terminal: judge a knot set and write its result."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jerkplan.output.results import write_result
from jerkplan.output.summary import RunInfo, Status, build_summary
from jerkplan.planning.report import TrajectoryReport, build_report
from jerkplan.problem.model import FloatArray, Problem


@dataclass(frozen=True)
class WrittenResult:
    """A result on disk: its report, its summary and where the two files are."""

    report: TrajectoryReport
    summary: dict[str, Any]
    csv_path: Path
    json_path: Path


def write_trajectory(
    problem: Problem,
    x: FloatArray,
    csv_path: Path,
    *,
    command: str,
    started: float,
    interrupted: bool = False,
    ga: dict[str, Any] | None = None,
    lower_bound: float | None = None,
    certified: bool = False,
    extra: dict[str, Any] | None = None,
) -> WrittenResult:
    """Judge ``x`` (shape (D,)) and write its CSV and JSON atomically.

    Args:
        started: ``time.perf_counter()`` when the command began, for ``wall_time_s``.
        interrupted: mark the result ``interrupted`` whatever its feasibility.
    """
    report = build_report(problem, x)
    status: Status = "feasible" if report.feasible else "infeasible"
    if interrupted:
        status = "interrupted"
    run = RunInfo(
        command=command,
        status=status,
        wall_time_s=time.perf_counter() - started,
        ga=ga,
        lower_bound=lower_bound,
        certified=certified,
        extra=extra or {},
    )
    summary = build_summary(problem, report, run)
    csv_written, json_written = write_result(csv_path, report, problem.joint_names, summary)
    return WrittenResult(
        report=report, summary=summary, csv_path=csv_written, json_path=json_written
    )
