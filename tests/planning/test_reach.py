"""End-effector goals end to end: solve the reach configs, judge the answer independently."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from jerkplan.problem.knots_file import load_knots
from jerkplan.problem.loader import load_problem
from jerkplan.robot.end_pose import pose_errors
from tests.robot.test_end_pose import _integrated_end_pose
from tests.support.solve_runs import run_solve

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["planar2dof-reach", "ur5-reach"])
def test_reach_config_solves_to_its_tolerance_under_exact_and_independent_judgement(
    name: str, tmp_path: Path
) -> None:
    config = ROOT / "configs" / f"{name}.yaml"
    out = tmp_path / "result.csv"
    done = run_solve(config, out, "--no-plots")
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.with_suffix(".json").read_text())
    assert result["status"] == "feasible"
    for kind in ("end_effector_position", "end_effector_orientation"):
        assert result["limits"][kind]["worst_margin"] >= 0.0
        assert not result["limits"][kind]["violated"]
    # the LP relaxes the goal (final positions anywhere in the box): staying still is optimal
    assert result["lower_bound"] == 0.0 and result["gap"] is None
    problem = load_problem(config)
    target = problem.goal_pose
    assert target is not None
    x = load_knots(out.with_suffix(".json"), problem)
    np.testing.assert_array_equal(x[-problem.robot.n_joints :], result["knots"]["goal_q"])
    # the base pose integrated by DOP853 (rtol 1e-12): within tolerance, up to the grid's
    # 1e-7 (tests/robot/test_end_pose.py), whatever jerkplan's own integration says
    position, rotation = _integrated_end_pose(problem, x)
    error = pose_errors(target, position[None], rotation[None])[0]
    assert error[0] <= target.position_tolerance + 1e-7
    assert error[1] <= target.orientation_tolerance + 1e-7
    # evaluate --knots result.json replays the same motion, its final positions included
    evaluated = tmp_path / "again.csv"
    again = subprocess.run(
        [
            sys.executable,
            "-m",
            "jerkplan",
            "evaluate",
            str(config),
            "--knots",
            str(out.with_suffix(".json")),
            "-o",
            str(evaluated),
            "--no-plots",
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert again.returncode == 0, again.stdout + again.stderr
    replayed = json.loads(evaluated.with_suffix(".json").read_text())
    for kind in ("end_effector_position", "end_effector_orientation"):
        assert replayed["limits"][kind]["worst_margin"] == pytest.approx(
            result["limits"][kind]["worst_margin"], abs=1e-12
        )
