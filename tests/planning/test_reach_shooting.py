"""Shooting on the joint goal: a kinematic optimum that reaches an end-effector target.

The target is the end pose of a known motion: the kinematic LP optimum to the joint goal
``KNOWN_Q`` from the planar demo's start (a half-turn of the shoulder, made by
bench/bench_reach.py's construction; its 4th target of seed 0). The IK aims with the
straight path's base rotation, 0.49 m and 0.39 rad off once the LP's path is taken, and
the restoration from there stalled infeasible before shooting existed.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from jerkplan.bound.lp import kinematic_bound
from jerkplan.planning.reach import SHOOTING_AIM, joint_goal_problem, shooting_start
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem
from jerkplan.robot.end_pose import pose_errors
from tests.robot.test_end_pose import _integrated_end_pose
from tests.support.solve_runs import run_solve

ROOT = Path(__file__).resolve().parents[2]
KNOWN_Q = np.array([4.563841, 0.521017])
"""rad, the known motion's final joint positions."""
GOAL = (
    "{end_effector: {position: [-1.686179498, -0.073411414], orientation: {angle: -3.062676565}}}"
)
"""The known motion's end pose (m, rad), to 9 decimals."""


def _config(tmp_path: Path) -> Path:
    text = (ROOT / "configs" / "planar2dof.yaml").read_text()
    lines = [
        f"  goal: {GOAL}" if line.startswith("  goal:") else line for line in text.splitlines()
    ]
    path = tmp_path / "reach.yaml"
    path.write_text(
        "\n".join(lines).replace("urdf: ../robots/", f"urdf: {ROOT / 'robots'}/") + "\n"
    )
    return path


def _known_objective(problem: Problem) -> float:
    """The LP optimum to ``KNOWN_Q``: the jerk of the motion that made the target."""
    fixed = joint_goal_problem(problem)
    goal = replace(fixed.spline.goal, q=KNOWN_Q)
    bound = kinematic_bound(replace(fixed, spline=replace(fixed.spline, goal=goal)))
    assert bound.x is not None
    return float(bound.value)


def test_shooting_reaches_the_target_with_the_known_motions_jerk(tmp_path: Path) -> None:
    problem = load_problem(_config(tmp_path))
    target = problem.goal_pose
    assert target is not None
    shot = shooting_start(problem)
    assert shot is not None
    x = shot.x
    # the end pose with the base integrated by DOP853, independently of jerkplan's scheme:
    # within the aim, up to the grid's 1e-7 (tests/robot/test_end_pose.py)
    position, rotation = _integrated_end_pose(problem, x)
    error = pose_errors(target, position[None], rotation[None])[0]
    assert error[0] <= SHOOTING_AIM * target.position_tolerance + 1e-7
    assert error[1] <= SHOOTING_AIM * target.orientation_tolerance + 1e-7
    # the fixed point is the known motion: its final positions and jerk, up to the target's
    # 9-decimal rounding and the aim (a few 1e-4 rad in the positions)
    np.testing.assert_allclose(x[-2:], KNOWN_Q, atol=1e-3)
    fixed = joint_goal_problem(problem)
    goal = replace(fixed.spline.goal, q=x[-2:])
    own = kinematic_bound(replace(fixed, spline=replace(fixed.spline, goal=goal)))
    assert own.value == pytest.approx(_known_objective(problem), rel=1e-3)


def test_shooting_is_only_for_inertial_end_effector_goals() -> None:
    assert shooting_start(load_problem(ROOT / "configs" / "planar2dof.yaml")) is None


@pytest.mark.slow
def test_a_target_the_restoration_alone_missed_solves_feasible(tmp_path: Path) -> None:
    out = tmp_path / "result.csv"
    done = run_solve(_config(tmp_path), out, "--no-plots")
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.with_suffix(".json").read_text())
    assert result["status"] == "feasible"
    problem = load_problem(_config(tmp_path))
    # no rougher than the motion that made the target (which is feasible), within 1e-3
    assert result["objective"]["value"] <= _known_objective(problem) * (1 + 1e-3)
