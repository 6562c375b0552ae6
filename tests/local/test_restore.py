"""Feasibility restoration: from points that break limits to nearby points that meet them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jerkplan.bound.lp import kinematic_bound
from jerkplan.limits import FEASIBILITY_TOLERANCE, LimitSet, Peaks
from jerkplan.local import Budget, RestoreSettings, polish, restore_feasibility
from jerkplan.local.judge import Judge
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import FloatArray, Problem
from tests.support.planar_tasks import CONFIG, KINEMATIC_LIMITS, write_problem


def _violation(problem: Problem, x: FloatArray) -> float:
    """Largest normalised violation by `LimitSet.violations` (not the restoration's merit)."""
    limit_set = LimitSet(problem, Peaks())
    return float(limit_set.violations(limit_set.motion(np.asarray(x)[None, :])).max())


def test_the_lp_optimum_of_the_paper_task_is_restored_nearby() -> None:
    problem = load_problem(CONFIG)
    bound = kinematic_bound(problem)
    assert bound.x is not None
    before = _violation(problem, bound.x)
    assert before > 0.1  # the LP optimum breaks the torque limit by ~18 %
    result = restore_feasibility(problem, bound.x)
    assert result.feasible and result.stop == "feasible"
    assert result.violation_before == pytest.approx(before, rel=1e-12)
    assert result.violation_after <= FEASIBILITY_TOLERANCE  # a located peak sits on it
    assert _violation(problem, result.x) <= FEASIBILITY_TOLERANCE
    # nearby: within the trust regions it could have used (0.05 doubling per iteration)
    reach = sum(min(0.05 * 2.0**k, 1.0) for k in range(result.iterations))
    assert np.abs(result.x - bound.x).max() <= reach + 1e-12


@pytest.mark.slow
def test_restoration_never_increases_the_violation_over_random_starts() -> None:
    """A property over 12 seeded starts around the LP optimum and the box: the result is the
    least-violating point seen, so it is never worse than the start, and a start that meets
    every limit is returned as it is."""
    problem = load_problem(CONFIG)
    bound = kinematic_bound(problem)
    assert bound.x is not None
    rng = np.random.default_rng(5)
    lower, upper = problem.search_lower, problem.search_upper
    starts = np.concatenate(
        [
            np.clip(bound.x + 0.3 * rng.normal(size=(6, bound.x.size)), lower, upper),
            lower + (upper - lower) * rng.random((6, bound.x.size)),
        ]
    )
    settings = RestoreSettings(max_iterations=15)
    restored = 0
    for x0 in starts:
        result = restore_feasibility(problem, x0, settings)
        assert result.violation_after <= result.violation_before
        # a located peak's value depends on the points its search used (a warm start or
        # not) by the interpolation error: ~1e-10 relative on these far-off starts
        assert _violation(problem, result.x) == pytest.approx(
            result.violation_after, rel=1e-9, abs=1e-12
        )
        assert result.feasible == (result.violation_after <= FEASIBILITY_TOLERANCE)
        if result.stop == "already-feasible":
            assert np.array_equal(result.x, x0) and result.iterations == 0
        restored += result.feasible and result.stop == "feasible"
    assert restored >= 6


@pytest.mark.slow
def test_an_impossible_torque_limit_gives_the_least_violating_point(tmp_path: Path) -> None:
    # 0.05 N m cannot move the arm through the paper task's 6 s: nothing is feasible
    problem = write_problem(tmp_path, KINEMATIC_LIMITS + "  tau: 0.05\n")
    bound = kinematic_bound(problem)
    assert bound.x is not None
    result = restore_feasibility(problem, bound.x, RestoreSettings(max_iterations=25))
    assert not result.feasible
    assert result.stop in {"stationary", "trust-region", "iterations"}
    assert 0.0 < result.violation_after < result.violation_before
    # a located peak's value depends on where its search started (to ~1e-10 relative)
    assert _violation(problem, result.x) == pytest.approx(result.violation_after, rel=1e-9)
    # the polish reports the same point as its infeasible start
    polished = polish(problem, bound.x)
    assert polished.stop == "infeasible-start" and not polished.feasible


def test_every_trajectory_evaluated_is_counted() -> None:
    problem = load_problem(CONFIG)
    bound = kinematic_bound(problem)
    assert bound.x is not None
    limit_set = LimitSet(problem, Peaks())
    computed = 0
    sample, linearise = limit_set.motion, limit_set.linearise

    class Counting:
        def __call__(self, X: FloatArray, *args):  # type: ignore[no-untyped-def]
            nonlocal computed
            computed += np.atleast_2d(X).shape[0]
            return sample(X, *args)

    class CountingLinearise:  # x and its 2 D perturbations, in one motion
        def __call__(self, x: FloatArray, *args):  # type: ignore[no-untyped-def]
            nonlocal computed
            computed += 2 * x.size + 1
            return linearise(x, *args)

    limit_set.motion = Counting()  # type: ignore[assignment]
    limit_set.linearise = CountingLinearise()  # type: ignore[assignment]
    judge = Judge(problem, limit_set)
    result = restore_feasibility(problem, bound.x, judge=judge)
    assert result.evaluations == computed == judge.evaluations > 0


def test_the_budget_stops_restoration_and_polish() -> None:
    problem = load_problem(CONFIG)
    bound = kinematic_bound(problem)
    assert bound.x is not None
    tight = restore_feasibility(problem, bound.x, budget=Budget(evaluations=1))
    assert tight.stop == "budget" and tight.iterations == 0
    result = polish(problem, bound.x, budget=Budget(evaluations=200))
    assert result.stop == "budget" and result.evaluations <= 200
    assert result.feasible and _violation(problem, result.x) <= FEASIBILITY_TOLERANCE
