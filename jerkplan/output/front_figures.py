"""Figures of a Pareto front: ``<stem>-front.png`` and ``<stem>-front-motion.png``.

``<stem>-front.png``: the front (:mod:`jerkplan.output.plots.front`). ``<stem>-front-motion.png``:
the motions of the front's two ends (best in the first objective, best in the second) side
by side at the same instants and scale (:func:`jerkplan.output.plots.motion.motion_side_by_side`),
so the trade-off is seen.

A jerk-time front (objectives ``[<jerk kind>, time]``) is drawn with the duration on the
horizontal axis (jerk against duration; with a base-attitude limit, each point's peak base
attitude against duration beside it, `jerkplan.output.plots.time_front`), and each end's
motion at its own durations: its total (the ``time`` column) times the split of the picked
point's ``config.task.durations``; the strip of base turns then spans the longest end.

Both are drawn from a :class:`~jerkplan.output.front_data.FrontData` alone (the front CSV's
arrays and the picked point's result.json), whether a solve holds it in memory or
:func:`jerkplan.output.front_reader.read_front_result` has read it from the files, so the
PNGs are the same bytes either way. An end's motion is its knots on the sample grid of the
task in ``config`` (robot rebuilt from ``config.robot``), its numbers rounded as its CSV
would hold them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from jerkplan.errors import InputError
from jerkplan.output.columns import as_written
from jerkplan.output.front_data import FrontData
from jerkplan.output.plots import PlotReport
from jerkplan.output.plots._common import plot_folder, save_png
from jerkplan.output.plots.front import FrontPicture, draw_front
from jerkplan.output.plots.motion import motion_side_by_side
from jerkplan.output.plots.motion_data import missing_motion, motion_from_result, result_robot
from jerkplan.output.plots.time_front import AttitudeSeries, draw_time_front
from jerkplan.output.result_data import FloatArray, ResultData, result_from_columns
from jerkplan.problem.free_durations import TIME_OBJECTIVE
from jerkplan.robot.report import motion_report
from jerkplan.trajectory.spline import BoundaryState, KnotSpline

__all__ = [
    "attitude_series",
    "end_result",
    "front_motion_path",
    "front_picture",
    "front_png_path",
    "write_front_figures",
]


def front_png_path(front: FrontData, out_dir: Path) -> Path:
    """``<stem>-front.png`` in ``out_dir``: the front CSV's stem."""
    return Path(out_dir) / f"{front.csv_path.stem}.png"


def front_motion_path(front: FrontData, out_dir: Path) -> Path:
    """``<stem>-front-motion.png`` in ``out_dir``."""
    return Path(out_dir) / f"{front.csv_path.stem}-motion.png"


def _title(front: FrontData) -> str:
    assert front.pick.document is not None
    return f"{front.pick.document.robot.name} · {front.problem_name}"


def missing_front(front: FrontData) -> str | None:
    """Why the front figure cannot be drawn, or None."""
    if len(front.kinds) < 2:
        return "one objective: a front needs two or three"
    if not front.block.feasible:
        return "no point met every limit (the file holds the least-violating one)"
    return None


def front_picture(front: FrontData) -> FrontPicture:
    """What the front figure shows: the points, knee and ends, the jerk bound and optimum."""
    block = front.block
    optimum, label = block.jerk_optimum, "single-objective optimum (LP-certified)"
    if optimum is None and block.polished_jerk_end and block.jerk_objective in front.kinds:
        column = front.kinds.index(block.jerk_objective)
        optimum = float(front.objectives[:, column].min())
        label = "single-objective jerk optimum (polished end)"
    order = list(range(len(front.kinds)))
    if _time_column(front) is not None:  # the duration on the horizontal axis
        order = [order[-1], *order[:-1]] if front.kinds[-1] == TIME_OBJECTIVE else order
    return FrontPicture(
        kinds=tuple(front.kinds[m] for m in order),
        units=tuple(block.units[m] for m in order),
        objectives=front.objectives[:, order],
        knee=block.knee,
        ends=tuple(front.end(front.kinds[m]) for m in order),
        jerk_kind=block.jerk_objective,
        jerk_lower_bound=block.jerk_lower_bound,
        jerk_optimum=optimum,
        optimum_label=label,
        title=_title(front),
    )


def missing_front_motion(front: FrontData) -> str | None:
    """Why the motions of the two ends cannot be drawn, or None."""
    reason = missing_front(front)
    if reason is None and front.size < 2:
        reason = "a front of one point has no two ends"
    if reason is None and (why := missing_motion(front.pick)) is not None:
        reason = why
    return reason


def _time_column(front: FrontData) -> int | None:
    """The column of the ``time`` objective of a jerk-time front, or None."""
    return front.kinds.index(TIME_OBJECTIVE) if TIME_OBJECTIVE in front.kinds else None


def _durations(front: FrontData, row: int) -> FloatArray:
    """Point ``row``'s durations (m+1,), s: the picked point's ``config.task.durations``,
    for a jerk-time front scaled to the row's total."""
    assert front.pick.document is not None
    durations = np.array(front.pick.document.config.task.durations, dtype=np.float64)
    column = _time_column(front)
    if column is None:
        return durations
    total, own = float(front.objectives[row, column]), float(durations.sum())
    if abs(total - own) <= 1e-12 * own:  # the picked point's total: its durations as written
        return durations
    return durations * (total / own)


def _spline(front: FrontData, row: int) -> KnotSpline:
    """Point ``row``'s spline, from ``config.task`` and ``config.sampling`` (`_durations`)."""
    assert front.pick.document is not None
    config = front.pick.document.config
    task = config.task

    def state(block: object) -> BoundaryState:
        return BoundaryState(
            *(np.array(getattr(block, k), dtype=np.float64) for k in ("q", "v", "a"))
        )

    return KnotSpline(
        start=state(task.start),
        goal=state(task.goal),
        durations=_durations(front, row),
        samples_per_segment=config.sampling.per_segment,
        free_goal=front.pick.document.knots.goal_q is not None,
    )


def end_result(front: FrontData, row: int) -> ResultData:
    """Point ``row`` of the front as the columns its trajectory CSV would hold (kinematics
    and base pose, 15 digits), with the picked point's result.json (robot, task, limits).

    Raises:
        InputError: the knots do not fit the task (``config.task``) or the robot of the JSON
            does not load.
    """
    pick = front.pick
    spline = _spline(front, row)
    x = front.knots[row]
    if x.shape != (spline.dimension,):
        raise InputError(
            f"expected {spline.dimension} knot values a point, found {x.size}",
            file=front.csv_path,
            field="q1_<j>",
        )
    kinematics = spline.samples(x[None, :])[0].reshape(4, -1, spline.n_joints)
    times = spline.sample_times.ravel()
    segments = np.repeat(np.arange(spline.n_segments), spline.samples_per_segment)
    robot = result_robot(pick)
    pose = motion_report(robot, times, *kinematics[:3]).base_pose
    columns = {
        "time": times,
        "segment": segments.astype(np.float64),
        "q": kinematics[0],
        "qd": kinematics[1],
        "qdd": kinematics[2],
        "jerk": kinematics[3],
        "base_position": pose[:, :3],
        "base_quaternion": pose[:, 3:7],
    }
    written = {key: as_written(values) for key, values in columns.items()}
    return result_from_columns(
        pick.csv_path, pick.json_path, pick.joint_names, written, pick.document
    )


def attitude_series(front: FrontData) -> AttitudeSeries | None:
    """For a jerk-time front whose problem limits the base attitude, each point's peak base
    attitude over its samples (rad, from the start attitude) and the limit; else None."""
    assert front.pick.document is not None
    limit = front.pick.document.config.limits.base_attitude
    if _time_column(front) is None or limit is None:
        return None
    peaks = [
        float(np.max(np.abs(motion_from_result(end_result(front, row)).base_turn())))
        for row in range(front.size)
    ]
    return AttitudeSeries(np.array(peaks), float(limit))


def front_motion_figure(front: FrontData) -> Figure:
    """The two ends (first two objectives) side by side, same instants, same scale."""
    motions, titles = [], []
    for kind in front.kinds[:2]:
        row = front.end(kind)
        values = ", ".join(
            f"{k} {v:.4g} {unit}"
            for k, v, unit in zip(
                front.kinds, front.objectives[row], front.block.units, strict=True
            )
        )
        motions.append(motion_from_result(end_result(front, row)))
        titles.append(f"best {kind} (point {row})\n{values}")
    figure = motion_side_by_side(motions, titles, title=f"Two ends of the front — {_title(front)}")
    if _time_column(front) is not None:  # ends of different totals: the strip spans both
        longest = max(float(motion.times[-1]) for motion in motions)
        for ax in figure.axes:
            if ax.get_xlabel() == "time [s]":
                ax.set_xlim(0.0, longest)
    return figure


def write_front_figures(front: FrontData, out_dir: Path) -> PlotReport:
    """Write ``<stem>-front.png`` and ``<stem>-front-motion.png`` into ``out_dir`` (created if
    needed), atomically; a figure the front cannot feed is skipped with the reason.

    Raises:
        InputError: ``out_dir`` cannot be created or written.
    """
    out_dir = plot_folder(out_dir)
    report = PlotReport()
    reason = missing_front(front)
    if reason is None:
        picture, path = front_picture(front), front_png_path(front, out_dir)
        attitude = attitude_series(front)
        if attitude is None:
            report.written.append(draw_front(picture, path))
        else:
            report.written.append(draw_time_front(picture, attitude, path))
    else:
        report.skipped.append(("front", reason))
    reason = missing_front_motion(front)
    if reason is None:
        path = front_motion_path(front, out_dir)
        try:
            save_png(front_motion_figure(front), path)
        except PermissionError as exc:
            raise InputError(f"cannot write: {exc.strerror}", file=path) from None
        report.written.append(path)
    else:
        report.skipped.append(("front_motion", reason))
    return report
