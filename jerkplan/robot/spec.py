"""What a problem file says about its robot, after validation (plain values, no Pinocchio)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

BaseKind = Literal["free-flyer", "planar", "fixed"]


@dataclass(frozen=True)
class SpacecraftSpec:
    """A spacecraft body added to the arm's root link.

    Attributes:
        mass: kg, > 0.
        inertia: shape (3, 3), kg m^2, about the spacecraft's centre of mass, root-link axes.
        com: shape (3,), m, the spacecraft's centre of mass in the root link frame.
    """

    mass: float
    inertia: NDArray[np.float64]
    com: NDArray[np.float64]


@dataclass(frozen=True)
class RobotSpec:
    """The validated ``robot:`` block of a problem file.

    Exactly one of ``urdf`` (an absolute path, already resolved against the problem file's
    folder) and ``example`` (an example-robot-data name such as ``ur5``) is set.
    """

    urdf: Path | None
    example: str | None
    base: BaseKind = "free-flyer"
    end_effector: str | None = None
    spacecraft: SpacecraftSpec | None = None
