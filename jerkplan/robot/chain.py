"""Per-joint constants of the arm, extracted once from a ``pin.Model`` for the batch dynamics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.robot.spec import BaseKind

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Chain:
    """The kinematic tree of the arm below the base, in pinocchio's joint order.

    Arm joint k (0..n-1) is pinocchio joint ``root_joint_id + 1 + k``. Every vector is in the
    frame named in its description; units SI.

    Attributes:
        base: root joint kind.
        parent: shape (n,), index of the parent arm joint, -1 for the base.
        place_rot: shape (n, 3, 3), rotation of joint k's frame in its parent's frame (at q = 0).
        place_pos: shape (n, 3), m, origin of joint k's frame in its parent's frame.
        axis: shape (n, 3), unit axis of joint k in its own frame.
        revolute: shape (n,), True for revolute (incl. continuous), False for prismatic.
        mass: shape (n,), kg, mass of the body carried by joint k.
        com: shape (n, 3), m, its centre of mass in joint k's frame.
        inertia: shape (n, 3, 3), kg m^2, its rotational inertia about its com, joint-k axes.
        base_mass: kg, the base body (root link plus spacecraft).
        base_com: shape (3,), m, its centre of mass in the base frame.
        base_inertia: shape (3, 3), kg m^2, about its com, base axes.
    """

    base: BaseKind
    parent: NDArray[np.int64]
    place_rot: Array
    place_pos: Array
    axis: Array
    revolute: NDArray[np.bool_]
    mass: Array
    com: Array
    inertia: Array
    base_mass: float
    base_com: Array
    base_inertia: Array

    @property
    def n(self) -> int:
        """Number of arm joints."""
        return int(self.parent.shape[0])


def root_joint_id(base: BaseKind) -> int:
    """Pinocchio joint index of the base body: 1 with a root joint, 0 (universe) if fixed."""
    return 0 if base == "fixed" else 1


def base_dofs(base: BaseKind) -> int:
    """Number of base velocity coordinates in Pinocchio's v: 6, 3 (planar) or 0 (fixed)."""
    return {"free-flyer": 6, "planar": 3, "fixed": 0}[base]


def build_chain(model: pin.Model, base: BaseKind) -> Chain:
    """Extract the arm's constants from ``model`` (whose arm joints are all 1-dof)."""
    root = root_joint_id(base)
    ids = list(range(root + 1, model.njoints))
    n = len(ids)
    parent = np.array([model.parents[j] - root - 1 for j in ids], dtype=np.int64)
    place_rot = np.array([model.jointPlacements[j].rotation for j in ids]).reshape(n, 3, 3)
    place_pos = np.array([model.jointPlacements[j].translation for j in ids]).reshape(n, 3)
    axis = np.zeros((n, 3))
    revolute = np.zeros(n, dtype=bool)
    q0 = pin.neutral(model)
    for k, j in enumerate(ids):
        jm = model.joints[j]
        jd = jm.createData()
        jm.calc(jd, q0)
        S = np.asarray(jd.S).reshape(6)
        if np.linalg.norm(S[3:]) > 0.5:
            revolute[k] = True
            axis[k] = S[3:]
        else:
            axis[k] = S[:3]
    mass = np.array([model.inertias[j].mass for j in ids], dtype=float).reshape(n)
    com = np.array([model.inertias[j].lever for j in ids]).reshape(n, 3)
    inertia = np.array([model.inertias[j].inertia for j in ids]).reshape(n, 3, 3)
    Yb = model.inertias[root]
    return Chain(
        base=base,
        parent=parent,
        place_rot=place_rot,
        place_pos=place_pos,
        axis=axis,
        revolute=revolute,
        mass=mass,
        com=com,
        inertia=inertia,
        base_mass=float(Yb.mass),
        base_com=np.array(Yb.lever, dtype=float).reshape(3),
        base_inertia=np.array(Yb.inertia, dtype=float).reshape(3, 3),
    )
