"""The start of an end-effector goal's search: the kinematic optimum to the IK's answer.

The kinematic LP of an end-effector goal relaxes the goal (final positions anywhere in the
search box), so its optimum usually stays still and is no start for the restoration. This
module fixes the final positions at the free-floating IK's answer (the spline's default goal,
`jerkplan.robot.inverse`), solves that joint goal's kinematic LP, and appends those positions:
a motion of least jerk within the kinematic limits that ends where the IK's straight path did.
Its end pose differs from the target only by the base rotation's dependence on the path,
which the restoration then removes.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from jerkplan.bound.lp import kinematic_bound
from jerkplan.problem.model import FloatArray, Problem


def joint_goal_problem(problem: Problem) -> Problem:
    """``problem`` with its final positions fixed at the spline's default goal (the IK's
    answer) and no end-effector target: a joint goal of the same decision layout but the
    last n entries."""
    limits = replace(problem.limits, end_effector_position=np.inf, end_effector_orientation=np.inf)
    spline = replace(problem.spline, free_goal=False)
    return replace(problem, spline=spline, limits=limits, goal_pose=None, goal_start=None)


def reach_start(problem: Problem) -> FloatArray | None:
    """For an end-effector goal, the kinematic LP optimum to the IK's final positions with
    those positions appended, shape (D,); None for a joint goal or when that LP has no
    optimum (the caller then starts from the relaxed LP's)."""
    if not problem.spline.free_goal:
        return None
    bound = kinematic_bound(joint_goal_problem(problem))
    if bound.x is None:
        return None
    x = np.concatenate([bound.x, problem.spline.goal.q])
    return np.asarray(np.clip(x, problem.search_lower, problem.search_upper))
