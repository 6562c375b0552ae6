"""The squared-integral QP step on programmes where HiGHS's active-set QP solver fails.

tests/data/qp_polish_steps.npz holds two QPs (D = 8) recorded from the polish of the paper's
task with ``objective: squared-integral`` (configs/planar2dof.yaml), rows already reduced to
the ones the box can break and scaled:

- ``cycling`` (94 rows, a 0.05 box): HiGHS 1.16 cycles on it without end (it reached any
  iteration limit tried, 1e6 iterations in 16 s; that polish spent minutes in one solve);
- ``flagged`` (11 rows, a 7.6e-7 box): HiGHS reports "Solve error" for a primal
  infeasibility of 1.01e-10 against its tolerance of 1e-10.

Each answer is checked independently of the solver that gave it: it meets every row, and
its Frank-Wolfe gap ``grad f(x) . x - min over the programme of grad f(x) . z`` (an LP,
scipy's HiGHS simplex) is zero to round-off, which for a convex QP certifies optimality.
"""

from __future__ import annotations

from pathlib import Path

import highspy
import numpy as np
import pytest
from scipy.optimize import linprog

from jerkplan.bound import qp

DATA = np.load(Path(__file__).resolve().parents[1] / "data" / "qp_polish_steps.npz")


def _case(name: str) -> tuple[np.ndarray, ...]:
    return tuple(DATA[f"{name}_{key}"] for key in ("A", "b", "lo", "hi", "H", "g"))


def _frank_wolfe_gap(
    A: np.ndarray,
    b: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    H: np.ndarray,
    g: np.ndarray,
    x: np.ndarray,
) -> float:
    gradient = H @ x + g
    lp = linprog(gradient, A_ub=A, b_ub=b, bounds=np.stack([lo, hi], axis=1), method="highs")
    assert lp.status == 0
    return float(gradient @ x - lp.fun)


@pytest.mark.parametrize("name", ["cycling", "flagged"])
def test_the_qp_step_solves_what_highs_alone_does_not(name: str) -> None:
    A, b, lo, hi, H, g = _case(name)
    x = qp._qp_once(highspy, A, b, lo, hi, H, g)
    assert isinstance(x, np.ndarray)
    assert np.all((x >= lo) & (x <= hi))
    # rows met to the accepted tolerance (the limits' normalised 1e-9)
    assert float((A @ x - b).max()) <= qp.QP_ROW_TOLERANCE
    # optimal: the gap is a sum of products of |f| ~ 663 and steps; 1e-9 relative of f is
    # round-off over 8 variables, far below the QP_TOLERANCE (1e-6) the certificate needs
    f = 0.5 * x @ H @ x + g @ x
    assert _frank_wolfe_gap(A, b, lo, hi, H, g, x) <= 1e-9 * abs(f)


def test_highs_is_capped_by_an_iteration_count() -> None:
    # a count, not a time, so that a run gives the same bytes on any machine
    A, b, lo, hi, H, g = _case("cycling")
    h = qp._highs_qp(highspy, A, b, lo, hi, H, g)
    assert h.getOptionValue("qp_iteration_limit")[1] == qp.QP_ITERATION_LIMIT
    h.run()
    assert h.getInfo().qp_iteration_count <= qp.QP_ITERATION_LIMIT


def test_rows_no_point_of_the_box_can_break_are_left_out() -> None:
    # hand-worked on the box [0, 1]^2: x0 + x1 <= 2.5 holds everywhere (largest value 2);
    # x0 - x1 <= 0.5 is broken at (1, 0); -x0 <= 0 holds with equality at x0 = 0 (kept: it
    # can bind); x0 + x1 <= 2 + 5e-10 comes within the tolerance at (1, 1) (kept)
    A = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, 0.0], [1.0, 1.0]])
    b = np.array([2.5, 0.5, 0.0, 2.0 + 5e-10])
    lo, hi = np.zeros(2), np.ones(2)
    assert qp.breakable_rows(A, b, lo, hi).tolist() == [False, True, True, True]
    # and on a recorded step: the rows left out hold at 2,000 random points of its box
    A, b, lo, hi, _, _ = _case("cycling")
    kept = qp.breakable_rows(A, b, lo, hi)
    points = np.random.default_rng(0).uniform(lo, hi, size=(2000, lo.size))
    assert np.all(points @ A[~kept].T <= b[~kept])
