"""The trajectory CSV's columns in one place: names, units, groups. Writer and reader share it.

One row per sample, SI units, radians. ``<j>`` stands for each joint name in model order, so
``q_<j>`` expands to ``q_joint1, q_joint2, ...``. Columns come in groups; a group is either
complete or absent, and a group whose cells are all ``nan`` means "not computed". The writer
writes every group of :data:`COLUMN_GROUPS` in this order; the reader requires the groups
marked ``required`` and ignores columns it does not know, so that writers may add columns.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

JOINT = "<j>"
"""Placeholder for a joint name in a column pattern (``q_<j>``)."""


@dataclass(frozen=True)
class ColumnGroup:
    """One group of CSV columns: all present or all absent.

    Attributes:
        key: the :class:`~jerkplan.output.result_data.ResultData` attribute that holds it.
        patterns: the column names, ``<j>`` expanding to every joint (``("q_<j>",)``) or fixed
            names (``("base_px", "base_py", "base_pz")``).
        unit: SI unit of every column of the group ("" when dimensionless).
        description: what the columns hold.
        required: whether every result CSV has the group.
    """

    key: str
    patterns: tuple[str, ...]
    unit: str
    description: str
    required: bool = False

    @property
    def per_joint(self) -> bool:
        """True for a group of one column per joint."""
        return any(JOINT in p for p in self.patterns)

    @property
    def scalar(self) -> bool:
        """True for a group of one fixed column: its values have shape (N,), not (N, k)."""
        return not self.per_joint and len(self.patterns) == 1

    @property
    def label(self) -> str:
        """The group's name in messages: ``tau_<j>``, ``base_p*``, ``manipulability``."""
        if self.per_joint or self.scalar:
            return self.patterns[0]
        common = self.patterns[0]
        for name in self.patterns[1:]:
            while not name.startswith(common):
                common = common[:-1]
        return common + "*"

    def columns(self, joint_names: Sequence[str]) -> tuple[str, ...]:
        """The group's column names for these joints, in order."""
        out: list[str] = []
        for pattern in self.patterns:
            if JOINT in pattern:
                out += [pattern.replace(JOINT, name) for name in joint_names]
            else:
                out.append(pattern)
        return tuple(out)


TIME = ColumnGroup("time", ("time",), "s", "sample time from the start", required=True)
SEGMENT = ColumnGroup(
    "segment",
    ("segment",),
    "",
    "segment index 0..m of the sample (an integer); a knot time is sampled twice, as the "
    "last sample of one segment and the first of the next",
    required=True,
)

#: Every column group, in the order the writer writes them.
COLUMN_GROUPS: tuple[ColumnGroup, ...] = (
    TIME,
    SEGMENT,
    ColumnGroup("q", ("q_<j>",), "rad", "joint position", required=True),
    ColumnGroup("qd", ("qd_<j>",), "rad/s", "joint velocity", required=True),
    ColumnGroup("qdd", ("qdd_<j>",), "rad/s^2", "joint acceleration", required=True),
    ColumnGroup("jerk", ("jerk_<j>",), "rad/s^3", "joint jerk", required=True),
    ColumnGroup("tau", ("tau_<j>",), "N m", "joint torque from the free-floating dynamics"),
    ColumnGroup(
        "base_position",
        ("base_px", "base_py", "base_pz"),
        "m",
        "base frame origin in the inertial frame (the start pose is the identity)",
    ),
    ColumnGroup(
        "base_quaternion",
        ("base_qx", "base_qy", "base_qz", "base_qw"),
        "",
        "base orientation in the inertial frame, unit quaternion (x, y, z, w)",
    ),
    ColumnGroup("base_force", ("base_force",), "N", "norm of the arm's force on the base"),
    ColumnGroup(
        "base_moment",
        ("base_moment",),
        "N m",
        "norm of the arm's moment on the base about its centre of mass",
    ),
    ColumnGroup(
        "base_attitude", ("base_attitude",), "rad", "angle of the base rotation from its start"
    ),
    ColumnGroup(
        "ee_position",
        ("ee_px", "ee_py", "ee_pz"),
        "m",
        "end-effector frame origin in the inertial frame",
    ),
    ColumnGroup(
        "manipulability",
        ("manipulability",),
        "",
        "free-floating manipulability sqrt(det(J J^T)) of the generalised Jacobian",
    ),
    ColumnGroup(
        "baseline_jerk",
        ("baseline_jerk_<j>",),
        "rad/s^3",
        "joint jerk of the baseline trajectory (the non-optimised reference)",
    ),
)

GROUPS_BY_KEY: dict[str, ColumnGroup] = {group.key: group for group in COLUMN_GROUPS}

JOINT_POSITION_PREFIX = "q_"
"""The ``q_<j>`` columns define the joints and their order."""


def csv_columns(joint_names: Sequence[str]) -> list[str]:
    """Header of the trajectory CSV for these joints (model order)."""
    return [name for group in COLUMN_GROUPS for name in group.columns(joint_names)]


def joint_names_of(header: Sequence[str]) -> tuple[str, ...]:
    """The joint names of a header, from its ``q_<j>`` columns, in column order."""
    prefix = JOINT_POSITION_PREFIX
    return tuple(name[len(prefix) :] for name in header if name.startswith(prefix))


NUMBER_FORMAT = "{:.15g}"
"""A CSV cell: 15 significant digits, which round-trip every value to 1e-15 relative."""


def as_written(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """``values`` (any shape) as the CSV holds them: rounded to `NUMBER_FORMAT` and read back,
    bit for bit what a reader of the file gets."""
    text = np.char.mod("%.15g", np.asarray(values, dtype=np.float64))
    return np.asarray(text.astype(np.float64))
