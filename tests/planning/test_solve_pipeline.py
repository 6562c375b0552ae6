"""The solve pipeline: it stops as soon as the answer is certified, and says where x came from."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jerkplan.bound.lp import kinematic_bound
from jerkplan.limits import LimitSet, Peaks
from jerkplan.planning.solve import SolveOptions, solve_problem
from jerkplan.problem.loader import load_problem
from tests.support.planar_tasks import CONFIG, KINEMATIC_LIMITS, write_problem

GENEROUS = KINEMATIC_LIMITS + "  tau: 50.0\n  base_force: 100.0\n  base_moment: 100.0\n"
"""The paper task's kinematic limits with dynamic limits far above what its LP optimum needs."""


def test_a_certified_lp_optimum_is_returned_without_running_the_ga(tmp_path: Path) -> None:
    problem = write_problem(tmp_path, GENEROUS)
    outcome = solve_problem(problem, SolveOptions(generations=5, population=10))
    bound = kinematic_bound(problem)
    assert bound.x is not None
    assert outcome.ga is None and outcome.polished is None
    assert outcome.certified and outcome.source == "lower-bound"
    assert np.array_equal(outcome.x, bound.x)
    limit_set = LimitSet(problem, Peaks())
    assert limit_set.feasible(limit_set.motion(outcome.x[None, :]))[0]


def test_force_search_runs_the_ga_and_still_returns_the_certified_optimum(
    tmp_path: Path,
) -> None:
    problem = write_problem(tmp_path, GENEROUS)
    outcome = solve_problem(problem, SolveOptions(generations=5, population=10, force_search=True))
    bound = kinematic_bound(problem)
    assert bound.x is not None
    assert outcome.ga is not None and outcome.ga.generations_run == 5
    assert outcome.certified and np.array_equal(outcome.x, bound.x)


@pytest.mark.slow
def test_a_binding_torque_limit_is_searched_and_polished() -> None:
    problem = load_problem(CONFIG)
    outcome = solve_problem(problem, SolveOptions(generations=20, population=20))
    assert outcome.ga is not None and not outcome.certified
    assert outcome.source in {"ga", "polish"}
    bound = kinematic_bound(problem)
    assert bound.value is not None
    assert outcome.ga.best_objective >= bound.value
