"""A Pareto front to an end-effector goal: every point meets the target, its files rebuild it."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import jerkplan
from jerkplan.errors import InputError
from jerkplan.output.front_figures import end_result
from jerkplan.output.front_reader import read_front_result
from jerkplan.robot.end_pose import pose_errors
from tests.robot.test_end_pose import _integrated_end_pose

ROOT = Path(__file__).resolve().parents[2]

FRONT = """\
robot:
  urdf: {urdf}
  base: free-flyer
  end_effector: end_effector
task:
  start: {{q: ["pi/18", "pi/25"]}}
  goal:
    end_effector:
      position: [0.84913, 1.31614]
      frame: inertial
      tolerance: {{position: 1.0e-4}}
  knots: 2
  durations: [2, 2, 2]
limits:
  q: {{lower: "-2*pi", upper: "2*pi"}}
  v: 1.2
  a: 1.0
  tau: 3.0
  base_force: 5.0
  base_moment: 3.0
objective: [segment-peak-sum, base-attitude]
ga: {{seed: 1, population: 24, generations: 20}}
sampling: {{per_segment: 30}}
"""
"""configs/planar2dof-reach.yaml's target by position alone (one final configuration per
base angle: a trade-off to search), a small GA."""


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, jerkplan.Solution]:
    folder = tmp_path_factory.mktemp("front-reach")
    config = folder / "front.yaml"
    config.write_text(FRONT.format(urdf=ROOT / "robots" / "planar2dof.urdf"))
    solution = jerkplan.solve(jerkplan.load_problem(config))
    solution.write(folder / "r.csv")
    return config, solution


@pytest.mark.slow
def test_every_point_of_a_reach_front_meets_the_target_independently_judged(
    written: tuple[Path, jerkplan.Solution],
) -> None:
    _, solution = written
    problem, front = solution.problem, solution.front
    assert front is not None and front.feasible
    assert "reach-start" in front.seeded
    target = problem.goal_pose
    assert target is not None
    for x in front.x:
        # the base pose integrated by DOP853 (rtol 1e-12), independent of jerkplan's own: the
        # tolerance up to the sample grid's 1e-7 (tests/robot/test_end_pose.py)
        position, rotation = _integrated_end_pose(problem, x)
        error = pose_errors(target, position[None], rotation[None])[0]
        assert error[0] <= target.position_tolerance + 1e-7
        report = jerkplan.evaluate(problem, x).report
        assert report.feasible
        margins = {limit.kind: limit.worst_margin for limit in report.limits}
        assert margins["end_effector_position"] >= 0.0


@pytest.mark.slow
def test_a_reach_front_picks_and_redraws_each_point_exactly(
    written: tuple[Path, jerkplan.Solution],
) -> None:
    config, solution = written
    problem, front = solution.problem, solution.front
    assert front is not None
    front_csv = config.with_name("r-front.csv")
    header = next(csv.reader(front_csv.open()))
    assert header[-2:] == ["goal_q_joint1", "goal_q_joint2"]
    read = read_front_result(front_csv)
    assert np.array_equal(read.knots, front.x)  # every bit, final positions included
    for k in range(front.x.shape[0]):
        picked = jerkplan.evaluate(problem, front=front_csv, pick=k)
        assert np.array_equal(picked.x, front.x[k])
        again = picked.write(config.with_name(f"pick{k}.csv")).result
        # the figures' rebuild of point k (from the three files) is the evaluated motion
        rebuilt = end_result(read, k)
        assert again.document is not None and again.document.knots.goal_q is not None
        np.testing.assert_array_equal(
            again.document.knots.goal_q, front.x[k, -problem.robot.n_joints :]
        )
        for key in ("q", "qd", "qdd", "jerk"):
            np.testing.assert_allclose(
                getattr(rebuilt, key), getattr(again, key), rtol=0.0, atol=1e-12
            )


@pytest.mark.slow
def test_a_reach_front_without_final_positions_is_refused_naming_the_column(
    written: tuple[Path, jerkplan.Solution], tmp_path: Path
) -> None:
    config, solution = written
    rows = list(csv.reader(config.with_name("r-front.csv").open()))
    old = tmp_path / "old-front.csv"
    with old.open("w", newline="") as file:
        csv.writer(file).writerows([row[:-2] for row in rows])  # as before goal_q_<j>
    with pytest.raises(InputError) as caught:
        jerkplan.evaluate(solution.problem, front=old, pick=0)
    assert caught.value.field == "goal_q_joint1"
    assert "final positions" in caught.value.message
