"""Judge a knot set and write its result: the commands' work, without any terminal.

This is the top of the result pipeline (planning below, output above): it judges ``x`` with
:func:`jerkplan.planning.report.build_report`, builds the summary model, writes both files
atomically and hands back the in-memory :class:`ResultData` the plots draw from.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from jerkplan.output.paths import check_output_paths
from jerkplan.output.result_data import ResultData, result_from_report
from jerkplan.output.result_schema import EvaluatedTime, GaBlock, ResultFile
from jerkplan.output.results import summary_path, write_result
from jerkplan.output.summary import RunInfo, Status, build_summary
from jerkplan.planning.report import TrajectoryReport, build_report
from jerkplan.problem.model import FloatArray, Problem

if TYPE_CHECKING:
    from jerkplan.output.result_parts import SolveParts


@dataclass(frozen=True)
class WrittenResult:
    """A result on disk and in memory.

    Attributes:
        report: the judged trajectory.
        summary: the result.json written, as its model.
        result: the same result as ``read_result(csv_path)`` gives (to 15 digits), for plots.
        csv_path, json_path: the two files written.
        front_csv: a front's ``<stem>-front.csv`` (`jerkplan.output.front`), or None.
    """

    report: TrajectoryReport
    summary: ResultFile
    result: ResultData
    csv_path: Path
    json_path: Path
    front_csv: Path | None = None


def write_trajectory(
    problem: Problem,
    x: FloatArray,
    csv_path: Path,
    *,
    command: str,
    started: float,
    interrupted: bool = False,
    ga: GaBlock | None = None,
    lower_bound: float | None = None,
    certified: bool = False,
    parts: SolveParts | None = None,
    report: TrajectoryReport | None = None,
    evaluated_time: EvaluatedTime | None = None,
) -> WrittenResult:
    """Judge ``x`` (shape (D,)) and write its CSV and JSON atomically.

    Args:
        started: ``time.perf_counter()`` when the command began, for ``wall_time_s``.
        interrupted: mark the result ``interrupted`` whatever its feasibility.
        report: ``build_report(problem, x)`` when the caller has already judged ``x``.
        evaluated_time: an evaluate's ``time`` block when there are no ``parts`` (`RunInfo`).

    Raises:
        InputError: ``csv_path`` breaks a rule of `jerkplan.output.paths` (checked before
            anything is judged or written), or the files cannot be written.
    """
    check_output_paths(csv_path, inputs=(problem.path, problem.robot.urdf_path))
    if report is None:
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
        parts=parts,
        evaluated_time=evaluated_time,
    )
    summary = build_summary(problem, report, run)
    csv_path = Path(csv_path)
    result = result_from_report(report, summary, csv_path, summary_path(csv_path))
    csv_written, json_written = write_result(result, summary)
    return WrittenResult(
        report=report,
        summary=summary,
        result=result,
        csv_path=csv_written,
        json_path=json_written,
    )
