"""The kinematic problem as a convex programme in the knot parameters.

Everything kinematic is affine in the decision vector ``x`` (shape (D,), layout of
`jerkplan.trajectory.spline`): the jerk polynomials of every segment (`JerkMap`) and the
position, velocity and acceleration at every grid sample. So ``segment-peak-sum`` and
``peak`` are linear programmes in ``(x, s)``, solved exactly by cutting planes
(`jerkplan.bound.cutting_planes`), and ``squared-integral`` is a convex quadratic programme,
solved by HiGHS and certified by its Frank-Wolfe gap (`jerkplan.bound.qp`).

The limits are the affine ones of `jerkplan.limits` (each `Limit.affine_rows`), on the grid
(`jerkplan.bound.rows`) and, where a solution breaks them between samples, at their exact
extremes (`jerkplan.bound.limit_cuts`); the search box of the problem is a variable bound:
the programme is the problem as posed, box included. `ConvexProgram` also takes extra linear
rows and a tighter box, which is how the polish adds linearised torque and base limits and
its trust region.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from jerkplan.bound.cutting_planes import CuttingPlaneLP
from jerkplan.bound.incremental import IncrementalLP
from jerkplan.bound.jerk_rows import JerkMap
from jerkplan.bound.limit_cuts import LimitCuts
from jerkplan.bound.qp import quadratic, solve_qp
from jerkplan.bound.rows import LINPROG_OPTIONS, limit_rows, scaled
from jerkplan.bound.solution import ProgramSolution
from jerkplan.limits import Certify, LimitSet
from jerkplan.problem.model import FloatArray, Problem


class ConvexProgram:
    """The kinematic programme of one problem, built once.

    Attributes:
        problem: the problem.
        dimension: D.
        lower, upper: the search box, shape (D,).
        limit_set: the problem's limits; its affine ones are this programme's rows.
        families: the kinds of the affine limits that are set, in `LIMIT_KINDS` order.
        limit_A, limit_b: their rows ``limit_A @ x <= limit_b``, shape (R, D), (R,), in the
            units of each limit (rad, rad/s, rad/s^2), from `Limit.affine_rows`.
        limit_family: shape (R,), index into ``families`` of each row.
        limit_first: shape (R,), the rows an LP solve starts from (`LimitRows.first`).
        jerk_matrix, jerk_offset: the jerk polynomials as ``x @ jerk_matrix + jerk_offset``,
            shapes (D, S, n, 3) and (S, n, 3), rad/s^3 (`JerkMap`).
        cuts: the cutting planes found so far at exact extremes between samples
            (`LimitCuts`); every solve holds them too.
        last_lp: the model of the last LP solve (`IncrementalLP`, over ``(x, s)``: its rows
            are those it ended with), or None.
        constant_violation: kinds whose limit is broken by a sample that does not depend on
            ``x`` at all (the start or goal state itself), in ``families`` order.
    """

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        spline = problem.spline
        self.spline = spline
        self.kind = problem.objective
        self.dimension = spline.dimension
        self.lower = np.asarray(problem.search_lower, dtype=np.float64)
        self.upper = np.asarray(problem.search_upper, dtype=np.float64)
        self.jerk = JerkMap(spline)
        self.jerk_matrix = self.jerk.matrix
        self.jerk_offset = self.jerk.offset
        # the polish judges feasibility: only peaks that can come near a limit matter
        self.limit_set = LimitSet(problem, Certify())
        rows = limit_rows(self.limit_set, spline)
        self.families = rows.families
        self.limit_A, self.limit_b = rows.A, rows.b
        self.limit_family = rows.family
        self.limit_first = rows.first
        self.constant_violation = rows.constant_violation
        self.cuts = LimitCuts(self.limit_set, spline)
        self.last_lp: IncrementalLP | None = None

    def limit_cuts(self, x: FloatArray, *, fill: bool = True) -> tuple[FloatArray, FloatArray]:
        """The limit cuts ``x`` (D,) breaks between samples, kept (`LimitCuts.new_cuts`)."""
        return self.cuts.new_cuts(x, fill=fill)

    def limit_rows(self, families: tuple[str, ...] | None = None) -> tuple[FloatArray, FloatArray]:
        """Rows of the named limit kinds only (default: all), ``(A, b)`` with ``A @ x <= b``."""
        if families is None:
            return self.limit_A, self.limit_b
        keep = np.isin(self.limit_family, [self.families.index(f) for f in families])
        return self.limit_A[keep], self.limit_b[keep]

    def quadratic(self) -> tuple[FloatArray, FloatArray, float]:
        """The squared-integral objective as ``x @ H @ x / 2 + g @ x + c`` (`qp.quadratic`)."""
        return quadratic(self.spline, self.jerk)

    def feasible(self, families: tuple[str, ...]) -> bool:
        """Whether the box and the named families admit any ``x`` (an LP with zero cost)."""
        if any(f in self.constant_violation for f in families):
            return False
        A, b = self.limit_rows(families)
        if A.shape[0] == 0:
            return bool(np.all(self.lower <= self.upper))
        A, b = scaled(A, b)
        result = linprog(
            np.zeros(self.dimension),
            A_ub=A,
            b_ub=b,
            bounds=np.stack([self.lower, self.upper], axis=1),
            method="highs",
            options=LINPROG_OPTIONS,
        )
        return bool(result.status == 0)

    def solve(
        self,
        extra_A: FloatArray | None = None,
        extra_b: FloatArray | None = None,
        lower: FloatArray | None = None,
        upper: FloatArray | None = None,
    ) -> ProgramSolution:
        """Minimise the problem's objective over the kinematic limits, the box and extra rows.

        Args:
            extra_A, extra_b: more rows ``extra_A @ x <= extra_b``, shapes (E, D), (E,).
            lower, upper: a box replacing the search box, shape (D,) each.

        Returns:
            the solution; ``value`` is a certified lower bound of this programme.
        """
        A = np.concatenate([self.limit_A, self.cuts.cut_A])
        b = np.concatenate([self.limit_b, self.cuts.cut_b])
        first = np.concatenate([self.limit_first, np.ones(self.cuts.cut_b.size, dtype=bool)])
        if extra_A is not None and extra_b is not None and extra_A.shape[0] > 0:
            A = np.concatenate([A, extra_A])
            b = np.concatenate([b, extra_b])
            first = np.concatenate([first, np.ones(extra_b.size, dtype=bool)])
        lo = self.lower if lower is None else lower
        hi = self.upper if upper is None else upper
        if self.constant_violation:
            return ProgramSolution(
                "infeasible",
                None,
                None,
                None,
                f"the fixed start or goal state breaks the {self.constant_violation[0]} limit",
            )
        if self.kind == "squared-integral":
            return solve_qp(self.spline, self.jerk, self.cuts, A, b, lo, hi)
        lp = CuttingPlaneLP(self.spline, self.kind, self.jerk, self.cuts, A, b, lo, hi, first)
        self.last_lp = lp.model
        return lp.solve()
