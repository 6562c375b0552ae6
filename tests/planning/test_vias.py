"""Via-points: joint vias are knots, Cartesian vias meet their tolerance, times are knots'."""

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


def _via_task(via: str, goal: str = '{q: ["pi/2", "pi/3"]}') -> str:
    """The planar robot with the paper's limits, to ``goal`` through ``via`` (YAML list)."""
    return (
        f"robot:\n  urdf: {ROOT / 'robots' / 'planar2dof.urdf'}\n"
        "task:\n"
        '  start: {q: ["pi/18", "pi/25"]}\n'
        f"  goal: {goal}\n"
        "  knots: 2\n"
        "  durations: [2, 2, 2]\n"
        f"  via: {via}\n"
        "limits:\n"
        '  q: {lower: "-2*pi", upper: "2*pi"}\n'
        "  v: 1.2\n  a: 1.0\n  tau: 3.0\n  base_force: 5.0\n  base_moment: 3.0\n"
        "ga: {seed: 1, population: 40, generations: 60}\n"
    )


VIAS = "[{time: 2.0, end_effector: {position: [2.1, 0.95]}}, {time: 4.0, q: [1.1, 0.74]}]"


@pytest.mark.slow
def test_joint_vias_are_knots_and_cartesian_vias_meet_their_tolerance(tmp_path: Path) -> None:
    path = tmp_path / "via.yaml"
    path.write_text(_via_task(VIAS))
    out = tmp_path / "result.csv"
    done = run_solve(path, out, "--no-plots")
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.with_suffix(".json").read_text())
    assert result["status"] == "feasible"
    # the joint via is knot 2, to the bit: the search box is closed there
    assert result["knots"]["q"][1] == [1.1, 0.74]
    entry = result["limits"]["via_end_effector_position"]
    assert not entry["violated"] and entry["worst_margin"] >= -1e-12
    # the Cartesian via under an independent integration of the base to t = 2 s (DOP853):
    # within tolerance up to the grid's ~1e-7 (tests/robot/test_end_pose.py)
    problem = load_problem(path)
    ((knot, target),) = problem.via_poses
    assert knot == 1
    x = load_knots(out.with_suffix(".json"), problem)
    position, rotation = _integrated_end_pose(problem, x, knot)
    error = pose_errors(target, position[None], rotation[None])[0]
    assert error[0] <= target.position_tolerance + 1e-7
    # the lower bound relaxes the Cartesian via but holds the joint via: no longer 0
    assert result["lower_bound"] > 0.0


def test_a_via_between_knots_is_exit_2_naming_the_nearest(tmp_path: Path) -> None:
    path = tmp_path / "via.yaml"
    path.write_text(_via_task("[{time: 2.5, q: [1.1, 0.74]}]"))
    done = subprocess.run(
        [sys.executable, "-m", "jerkplan", "validate", str(path)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    message = done.stdout + done.stderr
    assert done.returncode == 2, message
    assert "task.via[0].time" in message
    assert "knot 1 at 2 s" in message and "knot 2 at 4 s" in message
    assert "Traceback" not in message


def test_vias_leave_a_problem_without_them_as_it_was(tmp_path: Path) -> None:
    # the same file with an empty via list resolves to the same box and config as without
    plain = tmp_path / "plain.yaml"
    plain.write_text(_via_task("[]").replace("  via: []\n", ""))
    empty = tmp_path / "empty.yaml"
    empty.write_text(_via_task("[]"))
    a, b = load_problem(plain), load_problem(empty)
    np.testing.assert_array_equal(a.search_lower, b.search_lower)
    assert a.config == b.config and a.knot_q is None and a.via_poses == ()
