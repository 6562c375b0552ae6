"""Free durations with via-points: a via pins its knot's time, the total is searched."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import jerkplan
from jerkplan.bound.lp import certified, kinematic_bound
from jerkplan.planning.durations import at_durations

ROOT = Path(__file__).resolve().parents[2]

VIA_TASK = f"""\
robot:
  urdf: {ROOT / "robots" / "planar2dof.urdf"}
task:
  start: {{q: ["pi/18", "pi/25"]}}
  goal:  {{q: ["4*pi/3", "6*pi/5"]}}
  knots: 2
  durations: {{total: {{min: 3, max: 8}}, split: [0.25, 0.375, 0.375]}}
  via: [{{time: 2.0, q: [1.2, 1.0]}}]
limits:
  q: {{lower: "-2*pi", upper: "2*pi"}}
  v: 1.2
  a: 1.0
  tau: none
objective: time
ga: {{seed: 1, population: 16, generations: 10}}
"""
"""The paper's task through a joint via at 2 s (the end of the first segment of the nominal
8 s), kinematic limits only: the linear programme decides each total exactly."""

GRID_STEP = 0.02
"""s, the brute-force grid's spacing."""


def _lp_feasible(problem: jerkplan.Problem, durations: np.ndarray) -> bool:
    """Whether a motion at ``durations`` meets every (kinematic) limit: the LP optimum meets
    them at every instant, or the LP is infeasible (then no knots meet them at the samples)."""
    fixed = at_durations(problem, durations)
    bound = kinematic_bound(fixed)
    return bound.x is not None and certified(fixed, bound)


@pytest.mark.slow
def test_a_via_with_free_durations_lands_at_its_time_and_the_total_is_the_grids(
    tmp_path: Path,
) -> None:
    path = tmp_path / "via.yaml"
    path.write_text(VIA_TASK)
    problem = jerkplan.load_problem(path)
    solution = jerkplan.solve(problem)
    assert solution.status == "feasible"
    written = json.loads(solution.write(tmp_path / "via.csv").json_path.read_text())
    total = written["objective"]["value"]
    durations = solution.problem.spline.durations
    # the via's knot stays at its time, the two segments after it share the rest evenly
    assert durations[0] == 2.0
    assert durations[1] == pytest.approx(durations[2], rel=1e-15)
    assert durations.sum() == pytest.approx(total, rel=1e-12)
    knots = solution.problem.spline.knot_times
    assert knots[1] == 2.0
    np.testing.assert_array_equal(solution.x[:2], [1.2, 1.0])  # the via's q at knot 1
    assert solution.report.feasible
    assert total < 8.0
    # brute force: the shortest total on a grid at which the LP's knots meet every limit
    grid = np.arange(4.5, 6.0 + GRID_STEP / 2, GRID_STEP)
    feasible = [_lp_feasible(problem, np.array([2.0, (t - 2) / 2, (t - 2) / 2])) for t in grid]
    assert not feasible[0] and feasible[-1]
    shortest = grid[int(np.argmax(feasible))]
    # the search bisects with 8 solves from [3, 8]: within (8 - 3) / 2^7 of the shortest,
    # and a feasible total is never a grid step below the grid's shortest
    assert shortest - GRID_STEP <= total <= shortest + (8 - 3) / 2**7
    assert "pinned" in written["time"]
    assert written["lower_bound"] is None
