"""Free durations with an end-effector goal: the shortest motion that reaches the target."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import jerkplan
from jerkplan.errors import InputError
from jerkplan.planning.durations import at_durations, scale_knots
from jerkplan.robot.end_pose import pose_errors
from tests.robot.test_end_pose import _integrated_end_pose

ROOT = Path(__file__).resolve().parents[2]

REACH = (ROOT / "configs" / "planar2dof-reach.yaml").read_text()
SMALL_GA = "ga:\n  seed: 1\n  population: 16\n  generations: 10\n"


def _reach(tmp_path: Path, durations: str, objective: str, extra: str = "") -> Path:
    """configs/planar2dof-reach.yaml with ``durations``, ``objective`` and a small GA."""
    text = REACH.replace("../robots/", f"{ROOT / 'robots'}/")
    text = text.replace("  durations: [2, 2, 2]\n", f"  durations: {durations}\n{extra}")
    text = text.replace("objective: segment-peak-sum", f"objective: {objective}")
    text = text[: text.index("ga:\n")] + SMALL_GA + text[text.index("sampling:") :]
    path = tmp_path / "reach.yaml"
    path.write_text(text)
    return path


def _margins(solution: jerkplan.Solution) -> dict[str, float]:
    return {limit.kind: limit.worst_margin for limit in solution.report.limits}


def test_time_scaling_keeps_a_reach_motions_end_pose_and_final_positions(
    tmp_path: Path,
) -> None:
    problem = jerkplan.load_problem(_reach(tmp_path, "[2, 2, 2]", "segment-peak-sum"))
    n = problem.robot.n_joints
    rng = np.random.default_rng(4)
    for _ in range(3):  # seeded random knots in the box: the end pose is the path's alone
        x = rng.uniform(problem.search_lower, problem.search_upper)
        for s in (0.7, 1.6):
            scaled = scale_knots(problem, x, s)
            np.testing.assert_array_equal(scaled[-n:], x[-n:])  # final positions kept
            np.testing.assert_allclose(scaled[: 2 * n], x[: 2 * n], rtol=0, atol=0)
            np.testing.assert_allclose(scaled[2 * n : 4 * n], x[2 * n : 4 * n] / s, rtol=1e-15)
            moved = at_durations(problem, s * problem.spline.durations)
            before = _margins(jerkplan.evaluate(problem, x))
            after = _margins(jerkplan.evaluate(moved, scaled))
            # the same path on the same grid: the end pose to round-off (the margins are
            # m and rad, of order 1)
            for kind in ("end_effector_position", "end_effector_orientation"):
                assert after[kind] == pytest.approx(before[kind], abs=1e-10)


@pytest.mark.slow
def test_objective_time_reaches_the_target_no_slower_than_the_even_split(
    tmp_path: Path,
) -> None:
    # without the polish (each solve restores its start instead): a minute, not three
    fixed_problem = jerkplan.load_problem(_reach(tmp_path, "[2, 2, 2]", "segment-peak-sum"))
    fixed = jerkplan.solve(fixed_problem, polish=False)
    assert fixed.status == "feasible"  # the fixed even split of 6 s is feasible
    problem = jerkplan.load_problem(
        _reach(tmp_path, "{total: {min: 1.5, max: 6}, split: even}", "time")
    )
    solution = jerkplan.solve(problem, polish=False)
    assert solution.status == "feasible"
    written = json.loads(solution.write(tmp_path / "reach.csv").json_path.read_text())
    total = written["objective"]["value"]
    assert total <= 6.0  # at most the even split's total, found feasible above
    durations = np.array(written["time"]["durations"])
    np.testing.assert_allclose(durations, total / 3, rtol=1e-12)  # split even
    np.testing.assert_allclose(solution.problem.spline.durations, durations, rtol=0, atol=0)
    # judged exactly at its durations (every limit at every instant), and the end pose by an
    # independent DOP853 integration of the base (rtol 1e-12): within tolerance up to the
    # grid's 1e-7 (tests/robot/test_end_pose.py)
    margins = _margins(jerkplan.evaluate(solution.problem, solution.x))
    assert min(margins.values()) >= 0.0
    target = problem.goal_pose
    assert target is not None
    position, rotation = _integrated_end_pose(solution.problem, solution.x)
    error = pose_errors(target, position[None], rotation[None])[0]
    assert error[0] <= target.position_tolerance + 1e-7
    assert error[1] <= target.orientation_tolerance + 1e-7
    # the relaxed programme excludes no total: no lower bound is claimed
    assert written["lower_bound"] is None
    assert written["time"]["lower_bound"]["value"] == 0.0


def test_a_free_split_with_a_target_or_vias_and_a_time_front_with_vias_are_exit_2(
    tmp_path: Path,
) -> None:
    free = _reach(tmp_path, "{total: {min: 1.5, max: 6}, split: free}", "time")
    with pytest.raises(InputError) as caught:
        jerkplan.load_problem(free)
    assert caught.value.field == "task.durations.split"
    assert "end-effector goal" in caught.value.message
    via = '  via: [{time: 2.0, q: ["pi/6", "pi/6"]}]\n'
    vias = _reach(tmp_path, "{total: {min: 1.5, max: 6}, split: free}", "time", via)
    with pytest.raises(InputError) as caught:
        jerkplan.load_problem(vias)
    assert caught.value.field == "task.durations.split"
    assert "via" in caught.value.message
    front = _reach(
        tmp_path, "{total: {min: 1.5, max: 6}, split: even}", "[segment-peak-sum, time]", via
    )
    with pytest.raises(InputError) as caught:
        jerkplan.load_problem(front)
    assert caught.value.field == "objective"
    assert "via" in caught.value.message
