"""One result in memory, as the plots see it: the CSV's columns and the JSON's summary.

Two ways in, one object out: :func:`result_from_report` builds it from what a command holds
in memory (the report and the summary model it has just written), and
:func:`jerkplan.output.result_reader.read_result` builds it from the files. Both go through
:func:`result_from_columns` and :func:`summary_view`, so the figures cannot tell them apart.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from jerkplan.output.columns import COLUMN_GROUPS
from jerkplan.output.result_schema import JointBounds, ResultFile
from jerkplan.planning.report import TrajectoryReport

FloatArray = NDArray[np.float64]

#: Limit kinds of ``config.limits`` that are per joint, and the CSV quantity each bounds.
JOINT_LIMIT_KINDS = ("q", "v", "a", "tau")


@dataclass(frozen=True)
class JointLimits:
    """Per-joint lower and upper bounds of one quantity.

    Attributes:
        lower: shape (n,), in the quantity's SI unit; NaN where a joint has no lower bound.
        upper: shape (n,), same; NaN where a joint has no upper bound.
    """

    lower: FloatArray
    upper: FloatArray


@dataclass(frozen=True)
class ResultSummary:
    """What the plots use from ``result.json``, as arrays; ``document`` is the whole file.

    Attributes:
        path: the JSON file (read, or written).
        document: the validated result.json.
        status: ``feasible`` | ``infeasible`` | ``interrupted``.
        objective_kind, objective_value: the objective's name and value.
        knot_times: shape (m,), s, the inter-knot times from ``knots.time``.
        baseline_objective, baseline_description: the baseline trajectory's objective and what
            it is.
        lower_bound: a proven lower bound of the objective, when known.
        ga_seed, ga_population, ga_generations, ga_evaluations: the search's settings and cost.
        history_best, history_mean: shape (G,), objective of the best individual and the
            population mean per generation (NaN where not finite); None without a search.
        joint_limits: ``q`` [rad], ``v`` [rad/s], ``a`` [rad/s^2], ``tau`` [N m] -> limits.
        base_force_limit [N], base_moment_limit [N m], base_attitude_limit [rad]: norm limits.
        durations: shape (m+1,), s, the segment durations.
        robot_name: the robot's name.
        joint_names: the joint names in model order.
    """

    path: Path
    document: ResultFile | None = None
    status: str | None = None
    objective_kind: str | None = None
    objective_value: float | None = None
    knot_times: FloatArray | None = None
    baseline_objective: float | None = None
    baseline_description: str | None = None
    lower_bound: float | None = None
    ga_seed: int | None = None
    ga_population: int | None = None
    ga_generations: int | None = None
    ga_evaluations: int | None = None
    history_best: FloatArray | None = None
    history_mean: FloatArray | None = None
    joint_limits: Mapping[str, JointLimits] = field(default_factory=dict)
    base_force_limit: float | None = None
    base_moment_limit: float | None = None
    base_attitude_limit: float | None = None
    durations: FloatArray | None = None
    robot_name: str | None = None
    joint_names: tuple[str, ...] | None = None


@dataclass(frozen=True)
class ResultData:
    """One jerkplan result: the trajectory CSV's columns and, if any, the JSON summary.

    N samples, n joints. Knot times appear twice (last sample of one segment, first of the
    next), so ``time`` is non-decreasing, not increasing. Each array attribute is one group of
    :data:`jerkplan.output.columns.COLUMN_GROUPS` (same name as the group's ``key``).

    Attributes:
        csv_path: the CSV (read, or written).
        joint_names: the n joint names, model order, from the ``q_<j>`` headers.
        time: shape (N,), s.
        segment: shape (N,), int, segment index of each sample (0..m).
        q, qd, qdd, jerk: shape (N, n); rad, rad/s, rad/s^2, rad/s^3.
        tau: shape (N, n), N m, or None.
        base_position: shape (N, 3), m, base frame origin in the inertial frame, or None.
        base_quaternion: shape (N, 4), (x, y, z, w), base orientation, or None.
        base_force: shape (N,), N, norm of the force on the base, or None.
        base_moment: shape (N,), N m, norm of the moment about the base centre of mass, or None.
        base_attitude: shape (N,), rad, attitude change of the base, or None.
        ee_position: shape (N, 3), m, end-effector origin in the inertial frame, or None.
        manipulability: shape (N,), free-floating manipulability, or None.
        baseline_jerk: shape (N, n), rad/s^3, the baseline trajectory's jerk, or None.
        summary: the JSON summary, or None when there is none.
        blank: labels of optional column groups present but all NaN, hence None here
            (``tau_<j>``, ``base_p*``, ``base_q*``, ``ee_p*``, ``baseline_jerk_<j>`` or the
            scalar column's name).
    """

    csv_path: Path
    joint_names: tuple[str, ...]
    time: FloatArray
    segment: NDArray[np.int64]
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    jerk: FloatArray
    tau: FloatArray | None = None
    base_position: FloatArray | None = None
    base_quaternion: FloatArray | None = None
    base_force: FloatArray | None = None
    base_moment: FloatArray | None = None
    base_attitude: FloatArray | None = None
    ee_position: FloatArray | None = None
    manipulability: FloatArray | None = None
    baseline_jerk: FloatArray | None = None
    summary: ResultSummary | None = None
    blank: frozenset[str] = frozenset()

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return len(self.joint_names)

    @property
    def knot_times(self) -> FloatArray:
        """Shape (k,), s: the times where ``segment`` changes, else the JSON's knot times."""
        change = np.flatnonzero(np.diff(self.segment) != 0) + 1
        if change.size:
            return np.asarray(self.time[change], dtype=np.float64)
        if self.summary is not None and self.summary.knot_times is not None:
            return self.summary.knot_times
        return np.empty(0, dtype=np.float64)

    @property
    def document(self) -> ResultFile | None:
        """The validated result.json, or None without one."""
        return self.summary.document if self.summary is not None else None


def result_from_columns(
    csv_path: Path,
    joint_names: tuple[str, ...],
    groups: Mapping[str, FloatArray | None],
    summary: ResultSummary | None,
) -> ResultData:
    """The result of these column groups (group key -> values, absent or None = no group).

    Required groups must be given. An optional group whose values are all NaN (a writer's
    "not computed") becomes None and its label goes to ``blank``.
    """
    values: dict[str, FloatArray | None] = {}
    blank: set[str] = set()
    for group in COLUMN_GROUPS:
        data = groups.get(group.key)
        if data is None:
            if group.required:
                raise ValueError(f"column group {group.label} is required")
            values[group.key] = None
            continue
        data = np.ascontiguousarray(data, dtype=np.float64)
        if not group.required and bool(np.all(np.isnan(data))):
            blank.add(group.label)
            values[group.key] = None
            continue
        values[group.key] = data
    segment = values.pop("segment")
    assert segment is not None
    return ResultData(
        csv_path=Path(csv_path),
        joint_names=tuple(joint_names),
        segment=segment.astype(np.int64),
        summary=summary,
        blank=frozenset(blank),
        **values,  # type: ignore[arg-type]  # keys are the group keys, checked above
    )


def report_columns(report: TrajectoryReport) -> dict[str, FloatArray]:
    """Every column group's values for a judged trajectory (group key -> (N,) or (N, k))."""
    motion = report.motion
    k = report.kinematics
    return {
        "time": report.times,
        "segment": report.segments,
        "q": k[0],
        "qd": k[1],
        "qdd": k[2],
        "jerk": k[3],
        "tau": motion.tau,
        "base_position": motion.base_pose[:, :3],
        "base_quaternion": motion.base_pose[:, 3:7],
        "base_force": np.linalg.norm(motion.base_force, axis=1),
        "base_moment": np.linalg.norm(motion.base_moment, axis=1),
        "base_attitude": motion.base_attitude,
        "ee_position": motion.ee_position,
        "manipulability": motion.manipulability,
        "baseline_jerk": report.baseline_jerk,
    }


def _floats(values: list[float | None]) -> FloatArray:
    return np.array([math.nan if v is None else v for v in values], dtype=np.float64)


def _joint_limits(bounds: JointBounds) -> JointLimits:
    return JointLimits(lower=_floats(bounds.lower), upper=_floats(bounds.upper))


def summary_view(document: ResultFile, path: Path) -> ResultSummary:
    """The plots' view of a validated result.json."""
    ga = document.ga
    limits = document.config.limits
    history = ga.history if ga is not None else None
    best = _floats(history.best) if history is not None and history.best else None
    mean = _floats(history.mean) if history is not None and history.mean else None
    return ResultSummary(
        path=Path(path),
        document=document,
        status=document.status,
        objective_kind=document.objective.kind,
        objective_value=document.objective.value,
        knot_times=np.array(document.knots.time, dtype=np.float64),
        baseline_objective=document.baseline.objective,
        baseline_description=document.baseline.description,
        lower_bound=document.lower_bound,
        ga_seed=ga.seed if ga is not None else None,
        ga_population=ga.population if ga is not None else None,
        ga_generations=ga.generations if ga is not None else None,
        ga_evaluations=ga.evaluations if ga is not None else None,
        history_best=best,
        history_mean=mean,
        joint_limits={
            kind: _joint_limits(bounds)
            for kind in (*JOINT_LIMIT_KINDS, "jerk")
            if (bounds := getattr(limits, kind, None)) is not None
        },
        base_force_limit=limits.base_force,
        base_moment_limit=limits.base_moment,
        base_attitude_limit=limits.base_attitude,
        durations=np.array(document.config.task.durations, dtype=np.float64),
        robot_name=document.robot.name,
        joint_names=document.joint_names,
    )


def result_from_report(
    report: TrajectoryReport, document: ResultFile, csv_path: Path, json_path: Path
) -> ResultData:
    """The result a command holds in memory, the same object ``read_result`` gives for its
    files (up to the CSV's 15 significant digits)."""
    return result_from_columns(
        csv_path, document.joint_names, report_columns(report), summary_view(document, json_path)
    )
