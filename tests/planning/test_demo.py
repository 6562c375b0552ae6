"""`make demo`'s task: its solution meets every limit at every instant, by checks of its own.

Runs the whole solve of configs/planar2dof.yaml (GA, polish) once: about 10 s.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from jerkplan.limits import FEASIBILITY_TOLERANCE, Grid, LimitSet, Peaks
from jerkplan.planning.solve import SolveOptions, solve_problem
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values
from tests.support.hand_peaks import dense_peaks

pytestmark = pytest.mark.slow  # the demo's whole solve, about 10 s

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "planar2dof.yaml"

GRID_OPTIMUM = 2.5083415
"""The demo's objective when its limits held at the 50 samples per segment only."""


@pytest.fixture(scope="module")
def demo() -> tuple[Problem, FloatArray]:
    problem = load_problem(CONFIG)
    outcome = solve_problem(problem, SolveOptions())
    return problem, outcome.x


def test_the_demo_meets_its_limits_at_2000_samples_per_segment(
    demo: tuple[Problem, FloatArray],
) -> None:
    problem, x = demo
    fine = replace(problem, spline=replace(problem.spline, samples_per_segment=2000))
    grid = LimitSet(fine, Grid())
    assert grid.violations(grid.motion(x[None, :])).max() <= FEASIBILITY_TOLERANCE


def test_the_demo_meets_its_limits_by_the_hand_model_at_5000_points(
    demo: tuple[Problem, FloatArray],
) -> None:
    problem, x = demo
    peaks = dense_peaks(problem, x)
    limits = problem.limits
    # FEASIBILITY_TOLERANCE of the normalised limit: 3e-9 N m on the 3 N m torque
    assert (peaks["tau"][:2] <= limits.tau.upper * (1 + 1e-9)).all()
    assert (-peaks["tau"][2:] >= limits.tau.lower * (1 + 1e-9)).all()
    assert peaks["base_force"][0] <= limits.base_force * (1 + 1e-9)
    assert peaks["base_moment"][0] <= limits.base_moment * (1 + 1e-9)


def test_the_demo_objective_moves_by_less_than_a_thousandth(
    demo: tuple[Problem, FloatArray],
) -> None:
    problem, x = demo
    checker = LimitSet(problem, Peaks())
    assert checker.feasible(checker.motion(x[None, :]))[0]
    objective = float(objective_values(problem.spline, x[None, :], problem.objective)[0])
    # the continuous-time problem is tighter: its optimum can only be higher
    assert GRID_OPTIMUM * (1 - 1e-7) <= objective <= GRID_OPTIMUM * 1.001
