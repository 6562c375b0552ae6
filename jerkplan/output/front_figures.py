"""Figures of a Pareto front: ``<stem>-front.png`` and ``<stem>-front-motion.png``.

``<stem>-front.png``: the front (:mod:`jerkplan.output.plots.front`). ``<stem>-front-motion.png``:
the motions of the front's two ends (best in the first objective, best in the second) side
by side at the same instants and scale (:func:`jerkplan.output.plots.motion.motion_side_by_side`),
so the trade-off is seen.
"""

from __future__ import annotations

import math
from pathlib import Path

from jerkplan.output.plots._common import save_png
from jerkplan.output.plots.front import FrontPicture, draw_front
from jerkplan.output.plots.motion import motion_side_by_side
from jerkplan.output.plots.motion_data import motion_from_result
from jerkplan.output.result_data import ResultData, result_from_report
from jerkplan.output.results import summary_path
from jerkplan.output.summary import RunInfo, Status, build_summary
from jerkplan.planning.front import FrontOutcome
from jerkplan.planning.objectives import UNITS
from jerkplan.planning.report import build_report
from jerkplan.problem.model import Problem


def _finite(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


def front_png_path(csv_path: Path) -> Path:
    """``<stem>-front.png`` beside the trajectory CSV."""
    csv_path = Path(csv_path)
    return csv_path.with_name(f"{csv_path.stem}-front.png")


def front_picture(problem: Problem, outcome: FrontOutcome) -> FrontPicture:
    """What the front figure shows, from a front solve."""
    optimum, label = outcome.jerk_optimum, "single-objective optimum (LP-certified)"
    if optimum is None and outcome.polished and problem.objective in outcome.kinds:
        column = outcome.kinds.index(problem.objective)
        optimum = float(outcome.objectives[:, column].min())
        label = "single-objective jerk optimum (polished end)"
    ends = outcome.ends()
    return FrontPicture(
        kinds=outcome.kinds,
        units=tuple(UNITS[k] for k in outcome.kinds),
        objectives=outcome.objectives,
        knee=outcome.knee,
        ends=tuple(ends[k] for k in outcome.kinds),
        jerk_kind=problem.objective,
        jerk_lower_bound=_finite(outcome.bound.value),
        jerk_optimum=optimum,
        optimum_label=label,
        title=f"{problem.robot.name} · {problem.path.name}",
    )


def draw_front_figure(problem: Problem, outcome: FrontOutcome, csv_path: Path) -> Path | None:
    """Write ``<stem>-front.png``; None (nothing drawn) for a single objective or no front."""
    if len(outcome.kinds) < 2 or not outcome.feasible:
        return None
    return draw_front(front_picture(problem, outcome), front_png_path(csv_path))


def front_motion_path(csv_path: Path) -> Path:
    """``<stem>-front-motion.png`` beside the trajectory CSV."""
    csv_path = Path(csv_path)
    return csv_path.with_name(f"{csv_path.stem}-front-motion.png")


def _point_result(problem: Problem, outcome: FrontOutcome, row: int, csv_path: Path) -> ResultData:
    """Point ``row`` of the front as an in-memory result (nothing written), for figures."""
    report = build_report(problem, outcome.x[row])
    status: Status = "feasible" if report.feasible else "infeasible"
    run = RunInfo(command="solve", status=status, wall_time_s=0.0)
    summary = build_summary(problem, report, run)
    return result_from_report(report, summary, csv_path, summary_path(csv_path))


def draw_front_motion(problem: Problem, outcome: FrontOutcome, csv_path: Path) -> Path | None:
    """Write ``<stem>-front-motion.png``: the front's two ends (first two objectives) side by
    side, same instants, same scale; None for a front of one point."""
    if not outcome.feasible or outcome.x.shape[0] < 2 or len(outcome.kinds) < 2:
        return None
    ends = outcome.ends()
    rows = [ends[outcome.kinds[0]], ends[outcome.kinds[1]]]
    motions, titles = [], []
    for row, kind in zip(rows, outcome.kinds[:2], strict=True):
        values = ", ".join(
            f"{k} {v:.4g} {UNITS[k]}"
            for k, v in zip(outcome.kinds, outcome.objectives[row], strict=True)
        )
        motions.append(motion_from_result(_point_result(problem, outcome, row, csv_path)))
        titles.append(f"best {kind} (point {row})\n{values}")
    figure = motion_side_by_side(
        motions, titles, title=f"Two ends of the front — {problem.robot.name} · {problem.path.name}"
    )
    path = front_motion_path(csv_path)
    save_png(figure, path)
    return path
