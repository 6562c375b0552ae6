"""End-effector targets of a result's problem, as the path figure marks them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from jerkplan.output.plots._common import FloatArray
from jerkplan.output.result_data import ResultData


@dataclass(frozen=True)
class MarkedTarget:
    """One inertial end-effector target.

    Attributes:
        position: shape (3,), m (z 0 for a planar target of x, y).
        tolerance: m, the position tolerance (the radius of the circle drawn).
        label: ``goal`` or ``via at T s``.
    """

    position: FloatArray
    tolerance: float
    label: str


def _target(block: Any, label: str) -> MarkedTarget | None:
    if not isinstance(block, dict) or block.get("frame", "inertial") != "inertial":
        return None  # a spacecraft-frame target moves with the base: no fixed point to mark
    position = np.zeros(3)
    values = [float(v) for v in block["position"]]
    position[: len(values)] = values
    tolerance = float(block.get("tolerance", {}).get("position", 1e-4))
    return MarkedTarget(position=position, tolerance=tolerance, label=label)


def marked_targets(result: ResultData) -> list[MarkedTarget]:
    """The goal's and the Cartesian vias' inertial targets in ``config``; empty for a joint
    goal, a result without its JSON, or targets in the spacecraft frame."""
    if result.document is None:
        return []
    task = result.document.config.task
    found = [_target((task.goal.model_extra or {}).get("end_effector"), "goal target")]
    for via in (task.model_extra or {}).get("via", []):
        if isinstance(via, dict) and "end_effector" in via:
            found.append(_target(via["end_effector"], f"via target at {via['time']:g} s"))
    return [target for target in found if target is not None]
