"""The start of an end-effector goal's search: the kinematic optimum to the IK's answer.

The kinematic LP of an end-effector goal relaxes the goal (final positions anywhere in the
search box), so its optimum usually stays still and is no start for the restoration. This
module fixes the final positions at the free-floating IK's answer (the spline's default goal,
`jerkplan.robot.inverse`), solves that joint goal's kinematic LP, and appends those positions:
a motion of least jerk within the kinematic limits that ends where the IK's straight path did.
Its end pose differs from the target only by the base rotation's dependence on the path,
which a restoration with more programmes than the default then removes (Cartesian vias
too, which the LP relaxes).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from jerkplan.bound.lp import kinematic_bound
from jerkplan.limits import JudgementCache
from jerkplan.local import Budget, restore_feasibility
from jerkplan.local.budget import UNLIMITED
from jerkplan.local.restore import DEFAULT_RESTORE
from jerkplan.problem.model import FloatArray, Problem

RESTORE_ITERATIONS = 300
"""Programmes the first restoration may solve: a target's error starts at thousands of
tolerances, and each programme's trust region moves it only so far (the default 60 stopped
the planar vias at 75 tolerances)."""


def joint_goal_problem(problem: Problem) -> Problem:
    """``problem`` with its final positions fixed at the spline's default goal (the IK's
    answer) and no end-effector target: a joint goal of the same decision layout but the
    last n entries."""
    limits = replace(problem.limits, end_effector_position=np.inf, end_effector_orientation=np.inf)
    spline = replace(problem.spline, free_goal=False)
    return replace(problem, spline=spline, limits=limits, goal_pose=None, goal_start=None)


@dataclass(frozen=True)
class ReachStart:
    """The start of a problem with end-effector targets.

    Attributes:
        x: shape (D,), the least-violating point the restoration found.
        evaluations: trajectories the restoration judged.
    """

    x: FloatArray
    evaluations: int


def reach_start(
    problem: Problem, budget: Budget = UNLIMITED, cache: JudgementCache | None = None
) -> ReachStart | None:
    """For a problem with end-effector targets (a goal or Cartesian vias): the kinematic
    LP optimum (to the IK's final positions for an end-effector goal, with those appended),
    restored towards the targets with `RESTORE_ITERATIONS` programmes at most; None for a
    problem without targets or when that LP has no optimum (the caller then starts from
    the relaxed LP's)."""
    if not problem.spline.free_goal and not problem.via_poses:
        return None
    fixed = joint_goal_problem(problem) if problem.spline.free_goal else problem
    bound = kinematic_bound(fixed)
    if bound.x is None:
        return None
    goal = [problem.spline.goal.q] if problem.spline.free_goal else []
    x = np.clip(np.concatenate([bound.x, *goal]), problem.search_lower, problem.search_upper)
    settings = replace(DEFAULT_RESTORE, max_iterations=RESTORE_ITERATIONS)
    restored = restore_feasibility(problem, x, settings, budget=budget, cache=cache)
    return ReachStart(x=restored.x, evaluations=restored.evaluations)
