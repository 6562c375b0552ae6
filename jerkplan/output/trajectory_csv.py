"""The trajectory CSV of interfaces.md: one row per sample, SI units, radians."""

from __future__ import annotations

import io

import numpy as np

from jerkplan.planning.report import TrajectoryReport
from jerkplan.problem.model import FloatArray

NUMBER_FORMAT = "{:.15g}"
"""15 significant digits: round-trips every value to 1e-15 relative, stable across runs."""


def csv_columns(joint_names: tuple[str, ...]) -> list[str]:
    """Header of the trajectory CSV for these joints (model order)."""
    per_joint = [
        f"{prefix}_{name}" for prefix in ("q", "qd", "qdd", "jerk", "tau") for name in joint_names
    ]
    return [
        "time",
        "segment",
        *per_joint,
        "base_px",
        "base_py",
        "base_pz",
        "base_qx",
        "base_qy",
        "base_qz",
        "base_qw",
        "base_force",
        "base_moment",
        "base_attitude",
        "ee_px",
        "ee_py",
        "ee_pz",
        "manipulability",
        *(f"baseline_jerk_{name}" for name in joint_names),
    ]


def _table(report: TrajectoryReport) -> FloatArray:
    motion = report.motion
    k = report.kinematics
    return np.column_stack(
        [
            report.times,
            report.segments,
            k[0],
            k[1],
            k[2],
            k[3],
            motion.tau,
            motion.base_pose,
            np.linalg.norm(motion.base_force, axis=1),
            np.linalg.norm(motion.base_moment, axis=1),
            motion.base_attitude,
            motion.ee_position,
            motion.manipulability,
            report.baseline_jerk,
        ]
    )


def trajectory_csv(report: TrajectoryReport, joint_names: tuple[str, ...]) -> bytes:
    """The CSV text of ``report``, UTF-8, ``\\n`` line ends."""
    table = _table(report)
    header = csv_columns(joint_names)
    if table.shape[1] != len(header):
        raise AssertionError(f"{table.shape[1]} columns for a header of {len(header)}")
    out = io.StringIO()
    out.write(",".join(header) + "\n")
    segment_column = 1
    for row in table:
        cells = [NUMBER_FORMAT.format(value) for value in row]
        cells[segment_column] = str(int(row[segment_column]))
        out.write(",".join(cells) + "\n")
    return out.getvalue().encode("utf-8")
