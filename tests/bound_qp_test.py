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

DATA = np.load(Path(__file__).parent / "data" / "qp_polish_steps.npz")


def _case(name: str) -> tuple[np.ndarray, ...]:
    return tuple(DATA[f"{name}_{key}"] for key in ("A", "b", "lo", "hi", "H", "g"))


def _frank_wolfe_gap(A, b, lo, hi, H, g, x):  # type: ignore[no-untyped-def]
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
    # a programme with one far row added that holds on the whole box gives the same answer
    A, b, lo, hi, H, g = _case("flagged")
    far = np.ones((1, A.shape[1]))
    with_far = qp._qp_once(highspy, np.vstack([A, far]), np.append(b, far @ hi + 1.0), lo, hi, H, g)
    alone = qp._qp_once(highspy, A, b, lo, hi, H, g)
    assert isinstance(with_far, np.ndarray) and isinstance(alone, np.ndarray)
    assert with_far.tobytes() == alone.tobytes()
