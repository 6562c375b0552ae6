"""The ``squared-integral`` objective: a convex QP, solved by HiGHS and certified.

The objective is ``sum_i T_i integral_0^1 (p0 + p1 t + p2 t^2)^2 dt`` (rad^2/s^5) over every
segment i (duration ``T_i``, s) and joint, with the jerk coefficients ``p`` affine in the
knots (`JerkMap`): a quadratic with a closed-form Hessian (`quadratic`). It is solved by
HiGHS's QP solver (`highspy`), with the limit cuts added until the solution meets every
affine limit between samples, and certified by the Frank-Wolfe bound
``f(x) + min over the feasible set of grad f(x) . (z - x)`` (an LP), which is a lower bound
of a convex ``f`` from any ``x``.

HiGHS's active-set QP solver is not robust on the polish's programmes (thousands of rows,
most of them the same limit at neighbouring instants, inside a small trust region): it can
cycle without end (HiGHS issues 1583 and 2894; a squared-integral polish of the paper's task
spent minutes in one solve, deaf to signals), or refuse an optimum for a primal
infeasibility of 1e-10 against its 1e-10 tolerance. So each solve keeps only the rows that
some point of the box can break (`breakable_rows`), caps HiGHS's iterations
(`QP_ITERATION_LIMIT`, a count, so that the same problem gives the same bytes), accepts an
answer HiGHS flags that meets every row to `QP_ROW_TOLERANCE`, and otherwise re-solves with
SLSQP from HiGHS's last point, then from the box's centre.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linprog, minimize

from jerkplan.bound.cut_times import MAX_CUT_ROUNDS
from jerkplan.bound.jerk_rows import JerkMap
from jerkplan.bound.limit_cuts import LimitCuts
from jerkplan.bound.rows import LINPROG_OPTIONS, scaled
from jerkplan.bound.solution import ProgramSolution
from jerkplan.problem.model import FloatArray
from jerkplan.trajectory.objectives import objective_values
from jerkplan.trajectory.spline import KnotSpline

QP_TOLERANCE = 1e-6
"""Largest relative Frank-Wolfe gap accepted for a squared-integral optimum."""

QP_ITERATION_LIMIT = 20_000
"""HiGHS QP iterations per solve (a D = 8 solve of about 100 rows takes tens; a cycling one
of 94 rows reached 10,000 in 0.03 s, so the limit costs about 0.05 s)."""

_SLSQP_ITERATIONS = 500
"""SLSQP iterations of the fallback solve."""

QP_ROW_TOLERANCE = 1e-9
"""Largest excess over a row (each row scaled to a largest coefficient of 1) of an answer
accepted from a solve that did not end optimal: the limits' own normalised tolerance."""


def quadratic(spline: KnotSpline, jerk: JerkMap) -> tuple[FloatArray, FloatArray, float]:
    """The squared-integral objective as ``x @ H @ x / 2 + g @ x + c``: H (D, D), g (D,)."""
    gram = np.array([[1.0, 1 / 2, 1 / 3], [1 / 2, 1 / 3, 1 / 4], [1 / 3, 1 / 4, 1 / 5]])
    weight = spline.durations[:, None, None, None] * gram  # (S, 1, 3, 3)
    J = jerk.matrix  # (D, S, n, 3)
    c0 = jerk.offset  # (S, n, 3)
    WJ = np.einsum("sab,dsjb->dsja", np.broadcast_to(weight[:, 0], (J.shape[1], 3, 3)), J)
    H = 2.0 * np.einsum("dsja,esja->de", J, WJ)
    g = 2.0 * np.einsum("dsja,sja->d", WJ, c0)
    Wc = np.einsum("sab,sjb->sja", weight[:, 0], c0)
    return 0.5 * (H + H.T), g, float(np.sum(c0 * Wc))


def solve_qp(
    spline: KnotSpline,
    jerk: JerkMap,
    cuts: LimitCuts,
    A: FloatArray,
    b: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
) -> ProgramSolution:
    """Minimise the squared integral over the rows ``A x <= b`` (R, D), the box and the cuts.

    Args:
        spline, jerk: the problem's spline and its jerk map.
        cuts: the programme's limit cuts (grown by this solve).
        A, b: the rows, shapes (R, D), (R,).
        lo, hi: the box of ``x``, shape (D,) each.

    Returns:
        the solution; ``value`` is the Frank-Wolfe bound, within `QP_TOLERANCE` relative.
    """
    try:
        import highspy
    except ImportError:  # pragma: no cover - depends on the environment
        return ProgramSolution(
            "unsupported",
            None,
            None,
            None,
            "squared-integral needs the QP solver of highspy (pip install highspy)",
        )
    H, g, const = quadratic(spline, jerk)
    x = np.zeros(spline.dimension)
    for _ in range(MAX_CUT_ROUNDS):
        solved = _qp_once(highspy, A, b, lo, hi, H, g)
        if isinstance(solved, ProgramSolution):
            return solved
        x = solved
        new_A, new_b = cuts.new_cuts(x, fill=False)
        if new_A.shape[0] == 0:
            break
        A, b = np.concatenate([A, new_A]), np.concatenate([b, new_b])
    else:
        return ProgramSolution(
            "unsupported",
            x,
            None,
            None,
            f"limit cuts did not converge in {MAX_CUT_ROUNDS} rounds",
        )
    A_s, b_s = scaled(A, b)
    exact = float(objective_values(spline, x[None, :], "squared-integral")[0])
    # Frank-Wolfe certificate: f(z) >= f(x) + grad f(x) . (z - x) for every feasible z.
    gradient = H @ x + g
    result = linprog(
        gradient,
        A_ub=A_s if A_s.shape[0] else None,
        b_ub=b_s if A_s.shape[0] else None,
        bounds=np.stack([lo, hi], axis=1),
        method="highs",
        options=LINPROG_OPTIONS,
    )
    if result.status != 0:
        return ProgramSolution("unsupported", x, None, exact, f"certificate LP: {result.message}")
    bound = min(exact, exact + float(result.fun) - float(gradient @ x))
    model_value = float(0.5 * x @ H @ x + g @ x + const)
    if abs(model_value - exact) > 1e-9 * max(1.0, abs(exact)):
        return ProgramSolution(
            "unsupported", x, None, exact, "quadratic model disagrees with objective"
        )
    if exact - bound > QP_TOLERANCE * max(abs(exact), 1e-12):
        return ProgramSolution(
            "unsupported",
            x,
            None,
            exact,
            f"QP optimum not certified: Frank-Wolfe gap {exact - bound:.3g}",
        )
    return ProgramSolution("optimal", x, bound, exact, "QP optimum, Frank-Wolfe certified")


def _qp_once(
    highspy: Any,
    A: FloatArray,
    b: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    H: FloatArray,
    g: FloatArray,
) -> FloatArray | ProgramSolution:
    """One QP solve over the rows ``A x <= b`` (R, D) and the box [lo, hi] (D,): its x (D,),
    or why not (module docstring: HiGHS, then SLSQP where HiGHS fails)."""
    A_s, b_s = scaled(A, b)
    breakable = breakable_rows(A_s, b_s, lo, hi)
    A_s, b_s = A_s[breakable], b_s[breakable]
    h = _highs_qp(highspy, A_s, b_s, lo, hi, H, g)
    h.run()
    status = h.getModelStatus()
    if status == highspy.HighsModelStatus.kInfeasible:
        message = h.modelStatusToString(status)
        return ProgramSolution("infeasible", None, None, None, f"HiGHS QP: {message}")
    x = np.clip(np.asarray(h.getSolution().col_value, dtype=np.float64), lo, hi)
    if status == highspy.HighsModelStatus.kOptimal or (
        status == highspy.HighsModelStatus.kSolveError and _meets_rows(A_s, b_s, x)
    ):
        return x
    # HiGHS cycled or failed: SLSQP on the same rows from its last point, else from the
    # box's centre (from a point already at the optimum to rounding SLSQP can stop with
    # "positive directional derivative", not success)
    for start in (x, 0.5 * (lo + hi)):
        fallback = minimize(
            lambda z: 0.5 * z @ H @ z + g @ z,
            start,
            jac=lambda z: H @ z + g,
            method="SLSQP",
            bounds=np.stack([lo, hi], axis=1),
            constraints=[{"type": "ineq", "fun": lambda z: b_s - A_s @ z, "jac": lambda z: -A_s}],
            options={"maxiter": _SLSQP_ITERATIONS, "ftol": 1e-15},
        )
        z = np.clip(np.asarray(fallback.x, dtype=np.float64), lo, hi)
        if fallback.success and _meets_rows(A_s, b_s, z):
            return z
    message = h.modelStatusToString(status)
    return ProgramSolution("unsupported", None, None, None, f"HiGHS QP: {message}")


def breakable_rows(
    A_s: FloatArray, b_s: FloatArray, lo: FloatArray, hi: FloatArray
) -> NDArray[np.bool_]:
    """Which scaled rows ``A_s x <= b_s`` (R, D) some point of the box [lo, hi] (D,) breaks,
    or comes within `QP_ROW_TOLERANCE` of: (R,). The others hold on the whole box (a row's
    largest value over it is the sum of each term's larger end), so leaving them out does
    not change the programme."""
    reach = np.maximum(A_s * lo, A_s * hi).sum(axis=1)
    breakable: NDArray[np.bool_] = reach >= b_s - QP_ROW_TOLERANCE
    return breakable


def _meets_rows(A_s: FloatArray, b_s: FloatArray, x: FloatArray) -> bool:
    """Whether ``x`` (D,) meets every scaled row (R, D) to `QP_ROW_TOLERANCE`."""
    return A_s.shape[0] == 0 or float((A_s @ x - b_s).max()) <= QP_ROW_TOLERANCE


def _highs_qp(
    highspy: Any,
    A_s: FloatArray,
    b_s: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    H: FloatArray,
    g: FloatArray,
) -> Any:
    """A HiGHS model of ``min x @ H @ x / 2 + g @ x`` over ``A_s x <= b_s`` and the box."""
    D = lo.size
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("primal_feasibility_tolerance", 1e-10)
    h.setOptionValue("dual_feasibility_tolerance", 1e-10)
    h.setOptionValue("qp_regularization_value", 0.0)
    h.setOptionValue("qp_iteration_limit", QP_ITERATION_LIMIT)
    h.addVars(D, lo, hi)
    h.changeColsCost(D, np.arange(D, dtype=np.int32), g)
    if A_s.shape[0]:
        starts = (np.arange(A_s.shape[0]) * D).astype(np.int32)
        index = np.tile(np.arange(D, dtype=np.int32), A_s.shape[0])
        h.addRows(
            A_s.shape[0],
            np.full(A_s.shape[0], -np.inf),
            b_s,
            A_s.size,
            starts,
            index,
            A_s.ravel(),
        )
    lower_tri = np.tril(H)
    csc_index = [np.nonzero(lower_tri[:, col])[0] for col in range(D)]
    counts = np.array([len(ix) for ix in csc_index])
    starts_h = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int32)
    index_h = np.concatenate(csc_index).astype(np.int32)
    values_h = np.concatenate([lower_tri[ix, col] for col, ix in enumerate(csc_index)])
    h.passHessian(D, len(values_h), 1, starts_h, index_h, values_h)
    return h
