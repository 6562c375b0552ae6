"""Tasks of `bench.bench_quality`: kinematic-only problem files and the full paper task.

The loader fills torque limits from the URDF's ``effort`` (and a problem file cannot write an
infinite limit), so `load_kinematic` drops the torque limit after loading and checks that no
base limit is set: the result is a problem whose only limits are q, v and a, for which the
kinematic LP is the certified global optimum.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem

ROOT = Path(__file__).resolve().parent.parent
TASKS = Path(__file__).resolve().parent / "tasks"
FULL_TASK = ROOT / "configs" / "planar2dof.yaml"


@dataclass(frozen=True)
class KinematicTask:
    name: str
    path: Path
    note: str


KINEMATIC_TASKS: tuple[KinematicTask, ...] = (
    KinematicTask("paper-kinematic", TASKS / "paper-kinematic.yaml", "paper task, q/v/a only"),
    KinematicTask("three-knots", TASKS / "three-knots-unequal.yaml", "3 knots, unequal T"),
    KinematicTask("binding-va", TASKS / "binding-va.yaml", "|v| and |a| both bind"),
    KinematicTask("peak", TASKS / "peak-objective.yaml", "peak objective, 3 knots"),
    KinematicTask("ur5-1knot", TASKS / "ur5-1knot.yaml", "6-DOF UR5, 1 knot"),
    KinematicTask("ur5-2knots", TASKS / "ur5-2knots.yaml", "6-DOF UR5, 2 knots"),
)


def load_kinematic(path: Path) -> Problem:
    """Load a problem file that must be kinematic-only (``tau: none``, no base limits)."""
    problem = load_problem(path)
    if problem.limits.needs_dynamics:
        raise ValueError(f"{path}: a kinematic task must set tau: none and no base limits")
    return problem


def limit_use(problem: Problem, x: np.ndarray) -> tuple[float, float]:
    """max |v| / v-limit and max |a| / a-limit over the grid at ``x`` (nan when unset)."""
    samples = problem.spline.samples(x[None, :])  # (1, 4, S, Ns, n)
    out: list[float] = []
    for order, bounds in ((1, problem.limits.v), (2, problem.limits.a)):
        if not bounds.is_set:
            out.append(float("nan"))
            continue
        values = samples[0, order]
        ratio = np.maximum(values / bounds.upper, values / bounds.lower)
        out.append(float(np.max(ratio)))
    return out[0], out[1]
