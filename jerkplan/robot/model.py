"""The loaded robot: a Pinocchio model plus what jerkplan needs to plan with it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.robot.chain import Chain, base_dofs
from jerkplan.robot.spec import BaseKind

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Robot:
    """A robot ready for planning (compared by identity; treat every array as read-only).

    Joint coordinates are one number per arm joint (angle in rad or offset in m); continuous
    joints (pinocchio nq = 2) are planned as an unbounded angle and converted to (cos, sin)
    only when a Pinocchio configuration is built (see ``configuration.pin_configuration``).

    Attributes:
        name: the URDF's robot name.
        urdf_path: the URDF file read.
        base: root joint kind.
        model: the Pinocchio model, zero gravity, spacecraft body added to the root link.
        joint_names: the arm joints, model order.
        n_joints: n.
        q_lower, q_upper: shape (n,), position limits from the URDF, +-inf where none.
        v_limit: shape (n,), rad/s or m/s, |velocity| limit from the URDF, inf where none or 0.
        tau_limit: shape (n,), N m or N, |effort| limit from the URDF, inf where none or 0.
        ee_frame_id, ee_frame_name: the end-effector frame.
        chain: per-joint constants for the batch dynamics.
        idx_q: shape (n,), index of each arm joint's first coordinate in the Pinocchio q.
        continuous: shape (n,), True for joints stored as (cos, sin) by Pinocchio.
        task_rows: rows of the 6-row [linear; angular] Jacobian used for manipulability.
    """

    name: str
    urdf_path: Path
    base: BaseKind
    model: pin.Model
    joint_names: tuple[str, ...]
    n_joints: int
    q_lower: Array
    q_upper: Array
    v_limit: Array
    tau_limit: Array
    ee_frame_id: int
    ee_frame_name: str
    chain: Chain
    idx_q: NDArray[np.int64]
    continuous: NDArray[np.bool_]
    task_rows: tuple[int, ...]

    @property
    def n_base(self) -> int:
        """Number of base velocity coordinates in Pinocchio's v: 6, 3 (planar) or 0 (fixed)."""
        return base_dofs(self.base)
