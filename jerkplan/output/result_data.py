"""One result in memory, as the plots see it: the CSV's columns and the typed result.json.

Two ways in, one object out: :func:`result_from_report` builds it from what a command holds
in memory (the report, its columns rounded to the CSV's 15 digits, and the
:class:`~jerkplan.output.result_schema.ResultFile` it has just written), and
:func:`jerkplan.output.result_reader.read_result` builds it from the files. Both go through
:func:`result_from_columns`, so the figures cannot tell them apart. :func:`joint_limits` and
:func:`ga_history` read the document's per-joint limits and GA history as arrays.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from jerkplan.output.columns import COLUMN_GROUPS, as_written
from jerkplan.output.result_schema import JointBounds, ResultFile
from jerkplan.planning.report import TrajectoryReport

FloatArray = NDArray[np.float64]

#: Limit kinds of ``config.limits`` that are per joint, and the CSV quantity each bounds.
JOINT_LIMIT_KINDS = ("q", "v", "a", "tau", "jerk")


@dataclass(frozen=True)
class JointLimits:
    """Per-joint lower and upper bounds of one quantity.

    Attributes:
        lower: shape (n,), in the quantity's SI unit; -inf where a joint has no lower bound
            (the one marker of "no limit" in memory, as in `jerkplan.problem.model.Limits`).
        upper: shape (n,), same; +inf where a joint has no upper bound.
    """

    lower: FloatArray
    upper: FloatArray


@dataclass(frozen=True)
class ResultData:
    """One jerkplan result: the trajectory CSV's columns and, if any, its result.json.

    N samples, n joints. Knot times appear twice (last sample of one segment, first of the
    next), so ``time`` is non-decreasing, not increasing. Each array attribute is one group of
    :data:`jerkplan.output.columns.COLUMN_GROUPS` (same name as the group's ``key``).

    Attributes:
        csv_path: the CSV (read, or written).
        json_path: the result.json beside it (read, or written; it may not exist).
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
        document: the validated result.json, or None when there is none.
        blank: labels of optional column groups present but all NaN, hence None here
            (``tau_<j>``, ``base_p*``, ``base_q*``, ``ee_p*``, ``baseline_jerk_<j>`` or the
            scalar column's name).
    """

    csv_path: Path
    json_path: Path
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
    document: ResultFile | None = None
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
        if self.document is not None:
            return np.array(self.document.knots.time, dtype=np.float64)
        return np.empty(0, dtype=np.float64)


def result_from_columns(
    csv_path: Path,
    json_path: Path,
    joint_names: tuple[str, ...],
    groups: Mapping[str, FloatArray | None],
    document: ResultFile | None,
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
        json_path=Path(json_path),
        joint_names=tuple(joint_names),
        segment=segment.astype(np.int64),
        document=document,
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


def joint_limits(document: ResultFile | None, kind: str) -> JointLimits | None:
    """The per-joint limits of ``kind`` (``q``, ``v``, ``a``, ``tau``, ``jerk``) in
    ``config.limits`` (result.json's null read as -inf / +inf); None without a document or
    such limits."""
    if document is None:
        return None
    bounds: JointBounds | None = getattr(document.config.limits, kind, None)
    if bounds is None:
        return None
    lower = np.array([-math.inf if v is None else v for v in bounds.lower], dtype=np.float64)
    upper = np.array([math.inf if v is None else v for v in bounds.upper], dtype=np.float64)
    return JointLimits(lower=lower, upper=upper)


def ga_history(document: ResultFile | None) -> tuple[FloatArray | None, FloatArray | None]:
    """(best, mean): shape (G,) each, the objective of the best individual and the population
    mean per generation (NaN where not finite); None for a series the document lacks."""
    ga = document.ga if document is not None else None
    history = ga.history if ga is not None else None
    if history is None:
        return None, None
    best = _floats(history.best) if history.best else None
    mean = _floats(history.mean) if history.mean else None
    return best, mean


def result_from_report(
    report: TrajectoryReport, document: ResultFile, csv_path: Path, json_path: Path
) -> ResultData:
    """The result a command holds in memory, the same object ``read_result`` gives for its
    files: the columns rounded to the CSV's 15 significant digits, so that a figure drawn
    from memory is the one drawn from the files on any numpy and matplotlib."""
    columns = {key: as_written(values) for key, values in report_columns(report).items()}
    return result_from_columns(csv_path, json_path, document.joint_names, columns, document)
