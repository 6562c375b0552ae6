"""The default preset reaches the certified optimum of convex piecewise-linear minimax LPs.

Problem (the shape of the kinematic jerk problem): minimise sum_s max_j |A_sj . x - b_sj|
over a box, subject to G x <= h, with h chosen so that the constraints bind. Its optimum
comes from the LP
min sum t_s s.t. -t_s <= A_sj . x - b_sj <= t_s, G x <= h, solved by HiGHS.
Tolerance: within 1 % of the optimum (the brief's requirement), on each of 5 seeds.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.optimize import linprog

from jerkplan.ga import Evaluation, GASettings, run_ga

Problem = tuple[
    Callable[[NDArray[np.float64]], Evaluation], NDArray[np.float64], NDArray[np.float64], float
]


def minimax_problem(seed: int, D: int, S: int, J: int = 3, C: int = 3) -> Problem:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(S, J, D))
    b = rng.normal(size=(S, J))
    G = rng.normal(size=(C, D))
    lower, upper = -3.0 * np.ones(D), 3.0 * np.ones(D)

    def solve(G: NDArray[np.float64], h: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
        rows, rhs = [], []
        for s in range(S):
            for j in range(J):
                for sign in (1.0, -1.0):
                    row = np.zeros(D + S)
                    row[:D] = sign * A[s, j]
                    row[D + s] = -1.0
                    rows.append(row)
                    rhs.append(sign * b[s, j])
        rows.extend(np.hstack([G, np.zeros((G.shape[0], S))]))
        rhs.extend(h)
        lp = linprog(
            np.r_[np.zeros(D), np.ones(S)],
            A_ub=np.array(rows),
            b_ub=np.array(rhs),
            bounds=[(-3.0, 3.0)] * D + [(0.0, None)] * S,
            method="highs",
        )
        assert lp.status == 0
        return lp.x[:D], float(lp.fun)

    # constraints that cut the unconstrained optimum x_u off (G x_u = 2 h > h >= G 0),
    # so the GA must find a point on the constraint boundary, with x = 0 strictly feasible
    x_u, _ = solve(np.zeros((0, D)), np.zeros(0))
    G = np.sign(G @ x_u)[:, None] * G
    h = 0.5 * (G @ x_u)
    x_lp, optimum = solve(G, h)
    assert np.max(G @ x_lp - h) > -1e-7  # at least one constraint binds at the optimum

    norms = np.linalg.norm(G, axis=1)

    def fitness(X: NDArray[np.float64]) -> Evaluation:
        r = np.einsum("sjd,pd->psj", A, X) - b
        return Evaluation(
            objectives=np.abs(r).max(axis=2).sum(axis=1),
            violation=np.maximum(X @ G.T - h, 0.0) / norms,
        )

    return fitness, lower, upper, optimum


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(5))
def test_default_preset_within_one_percent_of_lp_optimum(seed: int) -> None:
    fitness, lower, upper, optimum = minimax_problem(100 + seed, D=8, S=6)
    result = run_ga(fitness, lower, upper, GASettings(), seed=seed)
    # the default stall rule ends the run once it has converged, within the 60,000 budget
    assert result.stop_reason in {"stall", "generations"} and result.evaluations <= 60_000
    assert result.feasible
    assert result.best_objective >= optimum * (1 - 1e-9)  # the LP is a certified lower bound
    assert result.best_objective <= 1.01 * optimum, (result.best_objective, optimum)


@pytest.mark.slow
def test_paper_preset_falls_short_of_default() -> None:
    # docs/method.md section 3: the paper's plain binary GA ends far from the optimum
    fitness, lower, upper, optimum = minimax_problem(100, D=8, S=6)
    paper = run_ga(fitness, lower, upper, GASettings(preset="paper"), seed=0)
    default = run_ga(fitness, lower, upper, GASettings(), seed=0)
    assert default.best_objective < paper.best_objective
    assert paper.best_objective > 1.01 * optimum
