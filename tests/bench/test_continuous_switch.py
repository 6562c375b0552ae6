"""bench_continuous's switch: inside it every `LimitSet` judges at the grid samples only.

It replaces the ContextVar jerkplan had for this benchmark; the reference is a set built
with the `Grid` rule outside the switch.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bench.bench_continuous import sample_grid_only
from jerkplan.limits import Grid, LimitSet, Peaks, Screen
from jerkplan.planning.fitness import ProblemFitness
from jerkplan.trajectory.baseline import baseline_knots
from tests.support.problem_files import paper_problem


def test_the_switch_makes_every_set_judge_at_the_grid_and_only_inside(tmp_path: Path) -> None:
    problem = paper_problem(tmp_path, "  tau: 3.0\n  base_force: 5.0\n  base_moment: 3.0\n")
    rng = np.random.default_rng(9)
    X = baseline_knots(problem.spline) + 0.3 * rng.normal(size=(6, problem.spline.dimension))
    grid = LimitSet(problem, Grid())
    expected = grid.violations(grid.motion(X))
    with sample_grid_only():
        inside = LimitSet(problem, Screen())
        fitness = ProblemFitness(problem)
    assert isinstance(inside.rule, Grid) and isinstance(fitness.limits.rule, Grid)
    np.testing.assert_array_equal(inside.violations(inside.motion(X)), expected)
    outside = LimitSet(problem, Peaks())
    assert isinstance(outside.rule, Peaks)
    # the exact rule finds the peaks between the samples: more than the grid somewhere
    assert np.any(outside.violations(outside.motion(X)) > expected + 1e-9)
