"""The polish: exact on kinematic problems, never worse and always feasible with dynamics."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from jerkplan.bound.lp import kinematic_bound
from jerkplan.limits import FEASIBILITY_TOLERANCE, Grid, LimitSet, Peaks
from jerkplan.local import PolishSettings, polish
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.baseline import baseline_knots
from jerkplan.trajectory.objectives import objective_values
from tests.support.planar_tasks import (
    CONFIG,
    CONTINUOUS_OPTIMUM,
    FREE_LIMITS,
    FREE_SEARCH,
    INSIDE_START,
    KINEMATIC_LIMITS,
    write_problem,
)

FEASIBLE_START = np.array(
    [1.045263, 1.038059, 3.289802, 2.973116, 1.007006, 0.978641, 1.01132, 0.827481]
)
"""A feasible point of configs/planar2dof.yaml (objective 3.104, torque margin 0.15 N m): the
best of 60,000 random draws (uniform in the box and around the baseline and the LP optimum)."""


def _max_violation(problem: Problem, x: FloatArray) -> float:
    checker = LimitSet(problem, Peaks())
    return float(checker.violations(checker.motion(np.asarray(x)[None, :])).max())


@pytest.mark.parametrize("objective", ["segment-peak-sum", "peak", "squared-integral"])
@pytest.mark.parametrize("limits", ["free", "kinematic"])
def test_polish_reaches_the_kinematic_optimum_without_dynamic_limits(
    objective: str, limits: str, tmp_path: Path
) -> None:
    if limits == "free":
        problem = write_problem(tmp_path, FREE_LIMITS, search=FREE_SEARCH, kinematic_only=True)
    else:
        problem = write_problem(tmp_path, KINEMATIC_LIMITS, kinematic_only=True)
    problem = dataclasses.replace(problem, objective=objective)  # type: ignore[arg-type]
    assert not problem.limits.needs_dynamics
    bound = kinematic_bound(problem)
    assert bound.value is not None
    # The kinematic feasible set is convex: convex combinations of the three objectives'
    # optima are feasible starting points away from this objective's optimum.
    corners = []
    for other in ("segment-peak-sum", "peak", "squared-integral"):
        x_other = kinematic_bound(dataclasses.replace(problem, objective=other)).x  # type: ignore[arg-type]
        assert x_other is not None
        corners.append(x_other)
    weights = np.random.default_rng(3).dirichlet(np.ones(3), size=4)
    starts = [baseline_knots(problem.spline), *(weights @ np.asarray(corners))]
    polished = 0
    for x0 in starts:
        if _max_violation(problem, x0) > FEASIBILITY_TOLERANCE:
            continue
        result = polish(problem, x0)
        polished += 1
        assert result.objective_after <= result.objective_before
        # the bound is exact (1e-9; 1e-6 for the QP), so 1e-6 relative is the brief's contract
        assert result.objective_after == pytest.approx(bound.value, rel=1e-6)
        assert _max_violation(problem, result.x) <= FEASIBILITY_TOLERANCE
    assert polished >= 4


@pytest.mark.slow
def test_polish_of_the_torque_bound_config_improves_and_stays_feasible() -> None:
    problem = load_problem(CONFIG)
    x0 = FEASIBLE_START
    assert _max_violation(problem, x0) <= FEASIBILITY_TOLERANCE
    result = polish(problem, x0)
    assert _max_violation(problem, result.x) <= FEASIBILITY_TOLERANCE
    exact = float(objective_values(problem.spline, result.x[None, :], problem.objective)[0])
    assert exact == pytest.approx(result.objective_after, rel=1e-14)
    assert result.objective_after <= result.objective_before
    # measured: 3.104 -> 2.508; the kinematic bound is 2.449, so the polish must land between
    bound = kinematic_bound(problem)
    assert bound.value is not None
    assert bound.value <= result.objective_after < 0.9 * result.objective_before
    # the torque limit is what stops it: some sample is within 1e-3 N m of 3 N m
    motion = LimitSet(problem, Peaks()).motion(result.x[None, :])
    assert motion.tau is not None and 3.0 - np.abs(motion.tau).max() < 1e-3


@pytest.mark.slow
def test_polish_never_worsens_random_feasible_starts() -> None:
    problem = load_problem(CONFIG)
    checker = LimitSet(problem, Peaks())
    rng = np.random.default_rng(11)
    X = FEASIBLE_START + 0.02 * rng.normal(size=(40, FEASIBLE_START.size))
    feasible = checker.violations(checker.motion(X)).max(axis=1) <= FEASIBILITY_TOLERANCE
    starts = X[feasible][:2]
    assert len(starts) >= 2
    for x0 in starts:
        result = polish(problem, x0, PolishSettings(max_iterations=10))
        assert result.objective_after <= result.objective_before
        assert _max_violation(problem, result.x) <= FEASIBILITY_TOLERANCE


@pytest.mark.slow
def test_an_infeasible_start_is_restored_then_polished() -> None:
    problem = load_problem(CONFIG)
    x0 = baseline_knots(problem.spline)  # breaks a and tau on this config
    assert _max_violation(problem, x0) > FEASIBILITY_TOLERANCE
    result = polish(problem, x0)
    assert result.restoration is not None and result.restoration.feasible
    assert result.feasible and _max_violation(problem, result.x) <= FEASIBILITY_TOLERANCE
    # the polish starts at the restored point: never worse than it
    restored = result.restoration.x
    f_restored = float(objective_values(problem.spline, restored[None, :], problem.objective)[0])
    assert result.objective_before == f_restored
    assert result.objective_after <= result.objective_before
    assert result.message.startswith("restored to feasibility")


STALLED_START = np.array(
    [
        1.0598149842912168,
        0.9771857468852172,
        3.3105249399577783,
        2.9645675608092965,
        1.0033428791119434,
        0.9358228426185649,
        1.0151967148516092,
        0.8936606485951326,
    ]
)
"""The GA best of seed 2 on configs/planar2dof.yaml when limits held at the samples only
(objective 2.5083895370): a vertex with the joint-1 torque pinned to -3 N m at two adjacent
samples, which the old polish hopped from to the neighbouring vertex (2.5083415)."""


@pytest.mark.slow
def test_a_grid_vertex_breaks_the_torque_limit_between_its_samples() -> None:
    problem = load_problem(CONFIG)
    grid = LimitSet(problem, Grid())
    assert grid.violations(grid.motion(STALLED_START[None, :])).max() <= FEASIBILITY_TOLERANCE
    # pinned at two adjacent samples, the torque peaks between them: 2e-3 N m over
    assert _max_violation(problem, STALLED_START) > 1e-4
    # the polish restores it first, then reaches the continuous-time optimum
    result = polish(problem, STALLED_START)
    assert _max_violation(problem, result.x) <= FEASIBILITY_TOLERANCE
    assert result.objective_after == pytest.approx(CONTINUOUS_OPTIMUM, rel=1e-6)


@pytest.mark.slow
def test_polish_reaches_the_continuous_time_optimum_from_inside() -> None:
    problem = load_problem(CONFIG)
    assert _max_violation(problem, INSIDE_START) <= FEASIBILITY_TOLERANCE
    result = polish(problem, INSIDE_START)
    assert result.objective_after <= result.objective_before
    assert result.objective_after == pytest.approx(CONTINUOUS_OPTIMUM, rel=1e-7)
    assert _max_violation(problem, result.x) <= FEASIBILITY_TOLERANCE
    exact = float(objective_values(problem.spline, result.x[None, :], problem.objective)[0])
    assert exact == pytest.approx(result.objective_after, rel=1e-13)  # batch round-off
