"""The kinematic lower bound: exact, below every feasible point, and honest about infeasibility."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.optimize import linprog, minimize

from jerkplan.bound.lp import certified, kinematic_bound
from jerkplan.limits import FEASIBILITY_TOLERANCE, LimitSet, Peaks
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.baseline import baseline_knots
from jerkplan.trajectory.objectives import objective_values
from tests.support.planar_tasks import (
    CONFIG,
    FREE_LIMITS,
    FREE_SEARCH,
    KINEMATIC_LIMITS,
    write_problem,
)


@pytest.fixture
def free_problem(tmp_path: Path) -> Problem:
    """The paper task with no binding limit (|v| knots up to 3 rad/s searched)."""
    return write_problem(tmp_path, FREE_LIMITS, search=FREE_SEARCH, kinematic_only=True)


@pytest.fixture
def kinematic_problem(tmp_path: Path) -> Problem:
    """The paper task with the kinematic limits of configs/planar2dof.yaml only."""
    return write_problem(tmp_path, KINEMATIC_LIMITS, kinematic_only=True)


def _with(problem: Problem, objective: str) -> Problem:
    return dataclasses.replace(problem, objective=objective)  # type: ignore[arg-type]


def _affine_by_evaluation(problem: Problem, times: FloatArray, order: int) -> tuple[Any, Any]:
    """Affine map x -> derivative ``order`` at real ``times`` built from `KnotSpline.evaluate`
    on unit vectors (independent of the maps the bound uses): rows (N, n, D), offset (N, n)."""
    spline = problem.spline
    D = spline.dimension
    offset = spline.evaluate(np.zeros(D), times, order)
    rows = np.stack([spline.evaluate(np.eye(D)[k], times, order) - offset for k in range(D)], -1)
    return rows, offset


def _dense_lp(problem: Problem, points: int) -> float:
    """The objective's LP with every segment's jerk sampled at ``points`` times as plain rows,
    and the q, v, a limits at the grid's sample times, all from `KnotSpline.evaluate`."""
    spline = problem.spline
    D, S, n = spline.dimension, spline.n_segments, spline.n_joints
    per_segment = problem.objective == "segment-peak-sum"
    n_s = S if per_segment else 1
    rows: list[FloatArray] = []
    rhs: list[FloatArray] = []
    for i in range(S):
        # just inside the segment so that evaluate picks segment i at both ends
        t = spline.knot_times[i] + spline.durations[i] * np.linspace(1e-12, 1 - 1e-12, points)
        jerk_rows, jerk_offset = _affine_by_evaluation(problem, t, 3)
        for j in range(n):
            for sign in (1.0, -1.0):
                block = np.zeros((points, D + n_s))
                block[:, :D] = sign * jerk_rows[:, j]
                block[:, D + (i if per_segment else 0)] = -1.0
                rows.append(block)
                rhs.append(-sign * jerk_offset[:, j])
    # the limits hold at every instant: at the same dense times as the jerk
    times = np.concatenate(
        [
            spline.knot_times[i] + spline.durations[i] * np.linspace(1e-12, 1 - 1e-12, points)
            for i in range(S)
        ]
    )
    for order, bounds in enumerate((problem.limits.q, problem.limits.v, problem.limits.a)):
        lim_rows, lim_offset = _affine_by_evaluation(problem, times, order)
        for j in range(n):
            for sign, bound in ((1.0, bounds.upper[j]), (-1.0, bounds.lower[j])):
                if np.isfinite(bound):
                    block = np.zeros((len(times), D + n_s))
                    block[:, :D] = sign * lim_rows[:, j]
                    rows.append(block)
                    rhs.append(sign * (bound - lim_offset[:, j]))
    box = [(lo, hi) for lo, hi in zip(problem.search_lower, problem.search_upper, strict=True)]
    result = linprog(
        np.concatenate([np.zeros(D), np.ones(n_s)]),
        A_ub=np.vstack(rows),
        b_ub=np.concatenate(rhs),
        bounds=box + [(0.0, None)] * n_s,
        method="highs",
    )
    assert result.status == 0, result.message
    return float(result.fun)


def test_paper_task_without_limits_has_the_known_lp_optimum(free_problem: Problem) -> None:
    bound = kinematic_bound(free_problem)
    assert bound.status == "optimal"
    assert bound.value is not None
    # docs/method.md section 3: "about 1.971 rad/s^3"
    assert bound.value == pytest.approx(1.971, abs=5e-4)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("objective", "which"),
    [("segment-peak-sum", "free"), ("segment-peak-sum", "kinematic"), ("peak", "kinematic")],
)
def test_bound_equals_a_densely_sampled_lp_from_slightly_above(
    objective: str, which: str, free_problem: Problem, kinematic_problem: Problem
) -> None:
    problem = _with(free_problem if which == "free" else kinematic_problem, objective)
    bound = kinematic_bound(problem)
    assert bound.status == "optimal" and bound.value is not None
    dense = _dense_lp(problem, 2001)
    # Sampling at spacing 1/2000 relaxes the quintic's peak: the dense LP is below, by at most
    # |p2| (spacing/2)^2 ~ 5 * 6e-8 rad/s^3; 1e-6 relative (plus LP round-off 1e-9) covers it.
    # The same spacing relaxes a limit binding between samples by at most |f''| (spacing/2)^2/2
    # of the limit, which moves the optimum by far less.
    assert dense <= bound.value + 1e-9
    assert bound.value - dense <= 1e-6 * bound.value


@pytest.mark.parametrize("objective", ["segment-peak-sum", "peak", "squared-integral"])
def test_bound_is_attained_by_its_own_knots(objective: str, kinematic_problem: Problem) -> None:
    problem = _with(kinematic_problem, objective)
    bound = kinematic_bound(problem)
    assert bound.status == "optimal" and bound.value is not None and bound.x is not None
    exact = float(objective_values(problem.spline, bound.x[None, :], objective)[0])
    assert bound.value <= exact
    tolerance = 1e-9 if objective != "squared-integral" else 1e-6
    assert exact - bound.value <= tolerance * max(1.0, exact)
    checker = LimitSet(problem, Peaks())
    violation = checker.violations(checker.motion(bound.x[None, :]))
    assert violation.max() <= FEASIBILITY_TOLERANCE


def _independent_squared_integral(problem: Problem) -> tuple[FloatArray, FloatArray, float]:
    """The squared-integral as a quadratic from 8-point Gauss-Legendre on `evaluate`'s jerk
    (exact for the degree-4 integrand): returns H, g, c with f = x H x / 2 + g x + c."""
    spline = problem.spline
    nodes, weights = np.polynomial.legendre.leggauss(8)
    times_list, w_list = [], []
    for i in range(spline.n_segments):
        T = spline.durations[i]
        times_list.append(spline.knot_times[i] + T * (nodes + 1.0) / 2.0)
        w_list.append(weights * T / 2.0)
    times, w = np.concatenate(times_list), np.concatenate(w_list)
    rows, offset = _affine_by_evaluation(problem, times, 3)  # (N, n, D), (N, n)
    H = 2.0 * np.einsum("k,kjd,kje->de", w, rows, rows)
    g = 2.0 * np.einsum("k,kjd,kj->d", w, rows, offset)
    return H, g, float(np.einsum("k,kj,kj->", w, offset, offset))


@pytest.mark.slow
def test_squared_integral_bound_matches_an_independent_solution(
    free_problem: Problem, kinematic_problem: Problem
) -> None:
    # No binding limit: the unconstrained minimiser of the independent quadratic.
    problem = _with(free_problem, "squared-integral")
    H, g, c = _independent_squared_integral(problem)
    x_free = np.linalg.solve(H, -g)
    assert np.all((x_free > problem.search_lower) & (x_free < problem.search_upper))
    value_free = 0.5 * x_free @ H @ x_free + g @ x_free + c
    bound = kinematic_bound(problem)
    assert bound.value is not None
    assert bound.value == pytest.approx(value_free, rel=1e-6)
    # With v and a limits: SLSQP on the independent quadratic and the evaluate-built limits.
    problem = _with(kinematic_problem, "squared-integral")
    H, g, c = _independent_squared_integral(problem)
    # the limits hold at every instant: dense times stand in for "every" (spacing 1/1000 of a
    # segment relaxes a limit binding between them by |f''| (T/2000)^2 / 2, about 1e-7)
    spline = problem.spline
    times = np.concatenate(
        [
            spline.knot_times[i] + spline.durations[i] * np.linspace(1e-12, 1 - 1e-12, 1001)
            for i in range(spline.n_segments)
        ]
    )
    rows_v, off_v = _affine_by_evaluation(problem, times, 1)
    rows_a, off_a = _affine_by_evaluation(problem, times, 2)
    A = np.concatenate([rows_v.reshape(-1, H.shape[0]), rows_a.reshape(-1, H.shape[0])])
    off = np.concatenate([off_v.ravel(), off_a.ravel()])
    lim = np.concatenate([np.full(off_v.size, 1.2), np.full(off_a.size, 1.0)])
    result = minimize(
        lambda x: 0.5 * x @ H @ x + g @ x + c,
        baseline_knots(problem.spline) * 0.0 + np.clip(x_free, -1, 1),
        jac=lambda x: H @ x + g,
        constraints=[
            {"type": "ineq", "fun": lambda x: lim - (A @ x + off), "jac": lambda x: -A},
            {"type": "ineq", "fun": lambda x: lim + (A @ x + off), "jac": lambda x: A},
        ],
        method="SLSQP",
        options={"ftol": 1e-14, "maxiter": 500},
    )
    assert result.success, result.message
    bound = kinematic_bound(problem)
    assert bound.value is not None
    # SLSQP meets constraints to ~1e-10, so its value may dip below the true optimum by that
    # order; the certified bound must agree to the QP tolerance of 1e-6 relative.
    assert bound.value == pytest.approx(float(result.fun), rel=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("objective", ["segment-peak-sum", "peak", "squared-integral"])
def test_bound_is_below_many_random_feasible_points(
    objective: str, kinematic_problem: Problem
) -> None:
    problem = _with(kinematic_problem, objective)
    bound = kinematic_bound(problem)
    assert bound.value is not None and bound.x is not None
    checker = LimitSet(problem, Peaks())
    lower, upper = problem.search_lower, problem.search_upper
    found = 0
    for seed in range(8):
        rng = np.random.default_rng(seed)
        # around the optimum at many scales, plus uniform draws in the box
        scales = rng.choice([1e-4, 1e-3, 1e-2, 1e-1, 1.0], size=(300, 1))
        X = np.clip(bound.x + scales * rng.normal(size=(300, bound.x.size)), lower, upper)
        X = np.vstack([X, rng.uniform(lower, upper, size=(100, bound.x.size))])
        feasible = checker.violations(checker.motion(X)).max(axis=1) <= FEASIBILITY_TOLERANCE
        values = objective_values(problem.spline, X[feasible], objective)
        found += int(feasible.sum())
        assert np.all(values >= bound.value)
    assert found > 200  # the test really compares against many points


def test_bound_is_below_the_baseline_when_the_baseline_is_feasible(free_problem: Problem) -> None:
    for objective in ("segment-peak-sum", "peak", "squared-integral"):
        problem = _with(free_problem, objective)
        x = baseline_knots(problem.spline)
        checker = LimitSet(problem, Peaks())
        assert checker.violations(checker.motion(x[None, :])).max() <= FEASIBILITY_TOLERANCE
        bound = kinematic_bound(problem)
        assert bound.value is not None
        assert bound.value <= objective_values(problem.spline, x[None, :], objective)[0]


def test_a_too_slow_velocity_limit_is_reported_infeasible_naming_velocity(
    tmp_path: Path,
) -> None:
    # about 4 rad in 6 s needs a mean 0.67 rad/s; 0.1 rad/s cannot do it.
    problem = write_problem(
        tmp_path,
        '  q: {lower: "-2*pi", upper: "2*pi"}\n  v: 0.1\n',
        search="  v: {lower: -0.1, upper: 0.1}\n",
        kinematic_only=True,
    )
    bound = kinematic_bound(problem)
    assert bound.status == "infeasible"
    assert bound.binding_family == "v"
    assert bound.value is None and bound.x is None
    assert "velocity" in bound.message


def test_an_acceleration_limit_too_low_is_named(tmp_path: Path) -> None:
    problem = write_problem(
        tmp_path, '  q: {lower: "-2*pi", upper: "2*pi"}\n  v: 3.0\n  a: 0.05\n', kinematic_only=True
    )
    bound = kinematic_bound(problem)
    assert bound.status == "infeasible"
    assert bound.binding_family == "a"


def test_generous_dynamic_limits_make_the_lp_optimum_certified(tmp_path: Path) -> None:
    problem = write_problem(
        tmp_path,
        KINEMATIC_LIMITS + "  tau: 100.0\n  base_force: 1000.0\n  base_moment: 1000.0\n",
    )
    assert problem.limits.needs_dynamics
    bound = kinematic_bound(problem)
    assert certified(problem, bound)


def test_the_torque_limit_of_the_shipped_config_is_not_certified() -> None:
    problem = load_problem(CONFIG)
    bound = kinematic_bound(problem)
    assert bound.status == "optimal"
    assert not certified(problem, bound)
    checker = LimitSet(problem, Peaks())
    motion = checker.motion(np.asarray(bound.x)[None, :])
    assert motion.tau is not None and np.abs(motion.tau).max() > 3.0
