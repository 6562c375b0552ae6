"""The start of an end-effector goal's search: the kinematic optimum to the IK's answer.

The kinematic LP of an end-effector goal relaxes the goal (final positions anywhere in the
search box), so its optimum usually stays still and is no start for the restoration. This
module fixes the final positions at the free-floating IK's answer (the spline's default goal,
`jerkplan.robot.inverse`), solves that joint goal's kinematic LP, and appends those positions:
a motion of least jerk within the kinematic limits that ends where the IK's straight path did.
Its end pose differs from the target only by the base rotation's dependence on the path,
which a restoration with more programmes than the default then removes (Cartesian vias
too, which the LP relaxes). Where that restoration stalls before the target (the base's
turn along the LP's path can differ from the straight path's by tenths of a radian),
`shooting_start` moves the joint goal until the LP's own motion reaches the target, and
the restoration starts again from there.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from jerkplan.bound.lp import kinematic_bound
from jerkplan.limits import JudgementCache, MotionSampler
from jerkplan.local import Budget, restore_feasibility
from jerkplan.local.budget import UNLIMITED
from jerkplan.local.restore import DEFAULT_RESTORE
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.end_pose import target_errors
from jerkplan.robot.inverse import solve_inverse, straight_path_rotations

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
    evaluations = restored.evaluations
    if restored.feasible or budget.spent(evaluations):
        return ReachStart(x=restored.x, evaluations=evaluations)
    shot = shooting_start(problem)
    if shot is None:
        return ReachStart(x=restored.x, evaluations=evaluations)
    evaluations += shot.evaluations
    left = None if budget.evaluations is None else budget.evaluations - evaluations
    again = restore_feasibility(
        problem, shot.x, settings, budget=replace(budget, evaluations=left), cache=cache
    )
    evaluations += again.evaluations
    better = again.feasible or again.violation_after < restored.violation_after
    return ReachStart(x=(again if better else restored).x, evaluations=evaluations)


SHOOTING_ITERATIONS = 16
"""Joint goals tried at most by `shooting_start`: each cuts the pose error by a roughly
constant factor (about 3 on the planar robot's half-turns)."""
SHOOTING_AIM = 0.1
"""`shooting_start` stops once both pose errors are within this fraction of their
tolerances, leaving the rest to the restoration."""


def shooting_start(problem: Problem) -> ReachStart | None:
    """For an inertial end-effector goal: a kinematic LP optimum to a joint goal whose end
    pose, with the base rotation of that very motion, is the target's (``x``, the final
    positions appended; ``evaluations``: the motions sampled); None for other goals or when
    the first LP has no optimum.

    The IK (`jerkplan.robot.inverse`) aims with the base rotation of the straight joint path;
    the LP's motion turns the base differently, and a restoration from that start can stall
    far from the target (a half-turn of the planar robot's shoulder). Shooting closes that
    gap: with ``R(x)`` the base rotation at the end of the LP motion ``x`` to the final
    positions ``qf`` and ``S(qf)`` the straight path's, the IK is solved again with the
    base rotation modelled as ``R(x) S(qf)^T S(qf')``, from ``qf``; its answer is the next
    joint goal. A fixed point is an LP optimum that reaches the target exactly.
    """
    target = problem.goal_pose
    if not problem.spline.free_goal or target is None or target.frame != "inertial":
        return None
    robot, q_start = problem.robot, problem.spline.start.q
    fixed = joint_goal_problem(problem)
    tolerance = np.array([target.position_tolerance, target.orientation_tolerance])
    q_final = problem.spline.goal.q
    sampler = MotionSampler(problem, dynamics=True, attitude=True)
    shot: ReachStart | None = None
    for iteration in range(SHOOTING_ITERATIONS):
        goal = replace(fixed.spline.goal, q=q_final)
        bound = kinematic_bound(replace(fixed, spline=replace(fixed.spline, goal=goal)))
        if bound.x is None:
            return shot
        x = np.clip(np.concatenate([bound.x, q_final]), problem.search_lower, problem.search_upper)
        shot = ReachStart(x=x, evaluations=iteration + 1)
        motion = sampler(x[None])
        assert motion.base_rotation is not None  # attitude=True
        rotation = motion.base_rotation[0, -1, -1]
        errors = target_errors(robot, target, q_start, q_final[None], rotation[None])[0]
        if np.all(errors <= SHOOTING_AIM * tolerance):
            break
        correction = rotation @ straight_path_rotations(robot, q_start, q_final[None])[0].T
        q_final = solve_inverse(
            robot,
            target,
            q_start,
            problem.search_q.lower,
            problem.search_q.upper,
            correction=correction,
            initial=q_final,
        ).q
    return shot
