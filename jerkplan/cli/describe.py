"""Rich renderings of a problem (for ``validate``) and of a result (for ``solve``).

Text that comes from the user (paths, robot, link and joint names) goes in as `Text`, never
as a markup string, so that ``[/x]`` in a joint name prints as it is.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from rich.console import Group
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from jerkplan.cli.clearance_table import clearance_table

if TYPE_CHECKING:
    from jerkplan.api import FloatArray, JointBounds, Problem, SolveOutcome, TrajectoryReport


def _g(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:.4g}"


def _interval(bounds: JointBounds, j: int) -> str:
    """``±u`` for a symmetric bound, ``[l, u]`` otherwise, ``-`` for none."""
    lower, upper = float(bounds.lower[j]), float(bounds.upper[j])
    if not (math.isfinite(lower) or math.isfinite(upper)):
        return "-"
    if lower == -upper:
        return f"±{_g(upper)}"
    return escape(f"[{_g(lower)}, {_g(upper)}]")


def problem_tables(problem: Problem) -> Group:
    """Robot, joints with limits, segments, objective and GA settings."""
    robot = problem.robot
    config = problem.config
    head = Table(title=Text(f"problem {problem.path}"), show_header=False, title_justify="left")
    head.add_column("key", style="bold")
    head.add_column("value")
    head.add_row("robot", Text(f"{robot.name} ({robot.urdf_path})"))
    head.add_row("base", robot.base)
    head.add_row("end effector", Text(robot.ee_frame_name))
    spacecraft = config["robot"]["spacecraft"]
    if spacecraft is not None:
        head.add_row("spacecraft", f"{spacecraft['mass']:g} kg added to the root link")
    limits = problem.limits
    head.add_row("base force limit", f"{_g(limits.base_force)} N")
    head.add_row("base moment limit", f"{_g(limits.base_moment)} N m")
    head.add_row("base attitude limit", f"{_g(limits.base_attitude)} rad")
    from jerkplan.api import UNITS

    unit = UNITS[problem.minimised]
    head.add_row("objective", escape(f"{problem.minimised} [{unit}]"))
    if problem.has_front:
        head.add_row("objectives (front)", escape(", ".join(problem.objectives)))
    head.add_row("decision vector", f"{problem.spline.dimension} knot parameters")
    target = problem.goal_pose
    if target is not None:  # the goal q column is then the IK's answer, the search's start
        where = ", ".join(f"{v:.6g}" for v in target.position[target.axes])
        head.add_row(
            "end-effector goal",
            escape(
                f"[{where}] m in the {target.frame} frame"
                + ("" if target.rotation is None else ", with orientation")
                + f"; within {target.position_tolerance:g} m"
                + ("" if target.rotation is None else f", {target.orientation_tolerance:g} rad")
            ),
        )
        if problem.goal_start is not None:
            head.add_row(
                "IK start",
                f"goal q below: {problem.goal_start[0]:.3g} m, {problem.goal_start[1]:.3g} rad "
                "from the target along the straight path",
            )
    for knot, via in problem.via_poses:
        where = ", ".join(f"{v:.6g}" for v in via.position[via.axes])
        head.add_row(f"via at knot {knot}", escape(f"end effector at [{where}] m ({via.frame})"))

    joints = Table(title="joints", title_justify="left")
    for column in (
        "joint",
        "start q",
        "goal q",
        "q [rad]",
        "v [rad/s]",
        "a [rad/s^2]",
        "tau [N m]",
        "search q [rad]",
        "search v [rad/s]",
    ):
        joints.add_column(escape(column))
    spline = problem.spline
    search_q, search_v = problem.search_q, problem.search_v
    for j, name in enumerate(problem.joint_names):
        joints.add_row(
            Text(name),
            _g(spline.start.q[j]),
            _g(spline.goal.q[j]),
            _interval(limits.q, j),
            _interval(limits.v, j),
            _interval(limits.a, j),
            _interval(limits.tau, j),
            _interval(search_q, j),
            _interval(search_v, j),
        )

    segments = Table(title="segments", title_justify="left")
    for column in ("segment", "polynomial", "start [s]", "end [s]", "duration [s]"):
        segments.add_column(escape(column))
    times = spline.knot_times
    for i in range(spline.n_segments):
        kind = "quintic" if i == spline.n_segments - 1 else "quartic"
        segments.add_row(str(i), kind, _g(times[i]), _g(times[i + 1]), _g(spline.durations[i]))

    ga = Table(title="genetic algorithm", show_header=False, title_justify="left")
    ga.add_column("key", style="bold")
    ga.add_column("value")
    for key, value in problem.config["ga"].items():
        ga.add_row(key, Text(_format_setting(value)))
    clearance = clearance_table(problem)
    if clearance is None:
        return Group(head, joints, segments, ga)
    return Group(head, joints, segments, clearance, ga)


def _format_setting(value: Any) -> str:
    if isinstance(value, dict):
        name = value.get("name")
        rest = ", ".join(f"{k}={v}" for k, v in value.items() if k != "name")
        return f"{name} ({rest})" if rest else str(name)
    return str(value)


def result_table(
    problem: Problem,
    report: TrajectoryReport,
    status: str,
    *,
    lower_bound: float | None = None,
    certified: bool = False,
    objectives: dict[str, float] | None = None,
) -> Table:
    """The short table ``solve`` and ``evaluate`` print at the end; ``objectives``: every
    objective's value by kind (a problem with several), one row each."""
    from jerkplan.api import UNITS

    unit = UNITS[problem.minimised]
    table = Table(title="result", show_header=False, title_justify="left")
    table.add_column("key", style="bold")
    table.add_column("value")
    table.add_row("status", status)
    table.add_row("objective", f"{report.objective:.6g} {unit} ({problem.minimised})")
    table.add_row("baseline", f"{report.baseline_objective:.6g} {unit}")
    for kind, value in (objectives or {}).items():
        if kind != problem.minimised:
            table.add_row(escape(kind), f"{value:.6g} {UNITS[kind]}")
    if lower_bound is not None:
        table.add_row("lower bound", f"{lower_bound:.6g} {unit}")
        if lower_bound > 0:
            gap = (report.objective - lower_bound) / lower_bound
            table.add_row(
                "gap", f"{100.0 * gap:.4g} %" + ("  (certified optimum)" if certified else "")
            )
        else:  # no relative gap to a zero bound (e.g. an end-effector goal's relaxed LP)
            table.add_row("gap", "none (the bound is 0)")
    for limit in report.limits:
        flag = "[red]violated[/]" if limit.violated else "met"
        table.add_row(f"margin {limit.kind}", f"{limit.worst_margin:.4g} {limit.unit} ({flag})")
    return table


def knots_table(problem: Problem, x: FloatArray, title: str) -> Table:
    """The inter-knots of decision vector ``x`` (shape (D,)): one row per knot and joint,
    so that it stays readable for any number of joints."""
    spline = problem.spline
    knots = spline.knots(x)
    table = Table(title=title, title_justify="left")
    for column in ("knot", "time [s]", "joint", "q [rad]", "v [rad/s]"):
        table.add_column(escape(column))
    for k in range(spline.n_knots):
        for j, name in enumerate(problem.joint_names):
            first = j == 0
            table.add_row(
                str(k + 1) if first else "",
                f"{spline.knot_times[k + 1]:.4g}" if first else "",
                Text(name),
                f"{knots[0, k, j]:.6g}",
                f"{knots[1, k, j]:.6g}",
                end_section=j == spline.n_joints - 1,
            )
    return table


def front_table(problem: Problem, outcome: SolveOutcome) -> Table:
    """A front's summary (``outcome.front`` set): objectives, size, ends, knee, hypervolume,
    search."""
    from jerkplan.api import UNITS

    front = outcome.front
    assert front is not None, "front_table needs a front"

    table = Table(title="front", show_header=False, title_justify="left")
    table.add_column("key", style="bold")
    table.add_column("value")
    kinds = front.kinds
    table.add_row("objectives", escape(", ".join(f"{k} [{UNITS[k]}]" for k in kinds)))
    table.add_row(
        "points",
        f"{front.x.shape[0]} "
        + ("feasible" if front.feasible else "(none feasible: the least-violating point)"),
    )

    def values(row: int) -> str:
        return ", ".join(_g(float(v)) for v in front.objectives[row])

    for kind, row in front.ends().items():
        table.add_row(f"end {kind}", f"point {row}: ({values(row)})")
    table.add_row("knee", f"point {front.knee}: ({values(front.knee)})")
    reference = ", ".join(_g(float(v)) for v in front.reference)
    table.add_row("hypervolume", f"{front.hypervolume:.6g} (reference {reference})")
    if outcome.bound.value is not None:
        table.add_row(f"{problem.objective} lower bound", _g(outcome.bound.value))
    if front.jerk_optimum is not None:
        table.add_row(f"{problem.objective} optimum", f"{_g(front.jerk_optimum)} (LP-certified)")
    ga = outcome.ga
    reasons = {"generations": "generation limit", "hypervolume-stall": "hypervolume stalled"}
    reason = reasons.get(outcome.stop_reason, outcome.stop_reason)
    if ga is None:  # a jerk-time front is one solve per total, with no front GA
        timed = "time" in front.kinds and not outcome.interrupted
        stop = "one solve per total" if timed else "interrupted"
    else:
        stop = f"{ga.generations_run} generations ({reason})"
    table.add_row("search", f"{outcome.settings.preset}, {stop}, {outcome.evaluations} evaluations")
    if front.seeded:
        table.add_row("seeded with", escape(", ".join(front.seeded)))
    return table
