"""The warm-started cutting-plane LP: the optimum of a cold solve of the rows it ends with.

`IncrementalLP` re-solves from its last basis after rows are added; `CuttingPlaneLP`
holds the grid rows lazily and adds cuts round by round. Both are checked against scipy's
``linprog`` (HiGHS, from nothing, presolve on) on the same rows: over seeded random LPs, the
bench tasks and seeded random limits. Objectives agree to 1e-9 relative (both solvers stop
at a 1e-10 feasibility tolerance on rows scaled to a largest entry of 1).
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.optimize import linprog

from jerkplan.bound.incremental import IncrementalLP
from jerkplan.bound.program import ConvexProgram
from jerkplan.bound.rows import scaled
from jerkplan.limits import FEASIBILITY_TOLERANCE, LimitSet, Peaks
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import FloatArray, JointBounds, Problem

ROOT = Path(__file__).resolve().parents[2]
TASKS = ROOT / "bench" / "tasks"
OPTIONS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


def _cold(
    cost: FloatArray, A: FloatArray, b: FloatArray, lower: FloatArray, upper: FloatArray
) -> Any:
    """scipy's linprog (HiGHS from nothing, presolve on) of ``min cost @ z``, ``A z <= b``."""
    return linprog(
        cost,
        A_ub=A,
        b_ub=b,
        bounds=np.stack([lower, upper], axis=1),
        method="highs",
        options=OPTIONS,
    )


@pytest.mark.slow
def test_warm_re_solves_equal_cold_solves_over_seeded_random_lps() -> None:
    rng = np.random.default_rng(12)
    for _ in range(40):
        n = int(rng.integers(2, 12))
        lp = IncrementalLP(rng.normal(size=n), -np.ones(n), np.ones(n))
        for _ in range(6):
            A = rng.normal(size=(int(rng.integers(1, 25)), n))
            A[rng.random(A.shape) < 0.3] = 0.0  # sparse rows, and some all-zero ones
            b = rng.uniform(0.05, 1.0, A.shape[0])  # z = 0 meets every row: feasible
            lp.add_rows(A, b)
            warm = lp.solve()
            cold = _cold(lp.cost, lp.rows, lp.rhs, lp.lower, lp.upper)
            assert warm.status == "optimal" and cold.status == 0
            assert warm.x is not None and warm.value is not None
            assert warm.value == pytest.approx(cold.fun, rel=1e-9, abs=1e-12)
            assert warm.value == pytest.approx(float(lp.cost @ warm.x), rel=1e-12, abs=1e-14)
            assert (lp.rows @ warm.x - lp.rhs).max() <= 1e-9
            assert (warm.x >= lp.lower - 1e-9).all() and (warm.x <= lp.upper + 1e-9).all()


def test_rows_that_admit_nothing_are_infeasible_warm_and_cold() -> None:
    rng = np.random.default_rng(3)
    lp = IncrementalLP(rng.normal(size=4), -np.ones(4), np.ones(4))
    lp.add_rows(rng.normal(size=(10, 4)), np.full(10, 0.5))
    assert lp.solve().status == "optimal"
    lp.add_rows(np.array([[1.0, 0.0, 0.0, 0.0]]), np.array([-2.0]))  # z0 <= -2, box z0 >= -1
    result = lp.solve()
    assert result.status == "infeasible" and result.x is None
    assert _cold(lp.cost, lp.rows, lp.rhs, lp.lower, lp.upper).status == 2


def _rounds(message: str) -> int:
    found = re.search(r"after (\d+) cutting-plane round", message)
    assert found, message
    return int(found.group(1))


def _check_against_cold(problem: Problem) -> float:
    """Solve warm; the cold LP of every grid row plus the rows the loop ended with agrees."""
    program = ConvexProgram(problem)
    solution = program.solve()
    assert solution.status == "optimal", solution.message
    assert solution.x is not None and solution.value is not None
    assert _rounds(solution.message) <= 8  # the bracket filling: a handful, not dozens
    lp = program.last_lp
    assert lp is not None
    n_s = lp.cost.size - program.dimension
    grid, grid_b = scaled(
        np.hstack([program.limit_A, np.zeros((program.limit_A.shape[0], n_s))]), program.limit_b
    )
    rows, rhs = np.concatenate([grid, lp.rows]), np.concatenate([grid_b, lp.rhs])
    cold = _cold(lp.cost, rows, rhs, lp.lower, lp.upper)
    assert cold.status == 0
    assert solution.value == pytest.approx(cold.fun, rel=1e-9)
    # the warm point meets every grid row, also those never added to its model
    scale = np.abs(program.limit_A).max(axis=1)
    assert ((program.limit_A @ solution.x - program.limit_b) / scale).max() <= 1e-9
    # and every limit at every instant (the continuous-time judge)
    judge = LimitSet(problem, Peaks())
    assert judge.violations(judge.motion(solution.x[None, :])).max() <= FEASIBILITY_TOLERANCE
    return solution.value


@pytest.mark.parametrize(
    "task", ["paper-kinematic", "binding-va", "peak-objective", "three-knots-unequal", "ur5-1knot"]
)
def test_the_cut_loop_ends_at_a_cold_solve_of_its_rows_on_the_bench_tasks(task: str) -> None:
    _check_against_cold(load_problem(TASKS / f"{task}.yaml"))


@pytest.mark.slow
def test_the_cut_loop_ends_at_a_cold_solve_of_its_rows_over_seeded_random_limits() -> None:
    base = load_problem(TASKS / "paper-kinematic.yaml")
    n = base.spline.n_joints
    rng = np.random.default_rng(2026)
    infeasible = 0
    for trial in range(10):
        v, a = rng.uniform(0.8, 2.0, n), rng.uniform(0.6, 2.0, n)
        limits = replace(base.limits, v=JointBounds(-v, v), a=JointBounds(-a, a))
        objective = ("segment-peak-sum", "peak")[trial % 2]
        problem = replace(base, limits=limits, objective=objective)  # type: ignore[arg-type]
        solution = ConvexProgram(problem).solve()
        if solution.status == "infeasible":
            # then the grid LP alone admits nothing either (cold, every row at once)
            program = ConvexProgram(problem)
            assert not program.feasible(program.families)
            infeasible += 1
            continue
        _check_against_cold(problem)
    assert infeasible < 10  # most draws are feasible: the loop itself was exercised
