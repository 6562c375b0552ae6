"""Exact judgement of candidate knots: the objective and whether every limit is met."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jerkplan.limits import LimitSet
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values


class Judge:
    """Exact objective and feasibility of P candidates in one vectorised call, counted.

    Attributes:
        evaluations: candidates judged so far, linearisations included.
    """

    def __init__(self, problem: Problem, limit_set: LimitSet) -> None:
        self.problem = problem
        self.limit_set = limit_set
        self.evaluations = 0

    def __call__(self, X: FloatArray) -> tuple[FloatArray, NDArray[np.bool_]]:
        """Objectives, shape (P,), and feasibility, shape (P,), of ``X``, shape (P, D)."""
        X = np.atleast_2d(X)
        self.evaluations += X.shape[0]
        objective = objective_values(self.problem.spline, X, self.problem.objective)
        return objective, self.limit_set.feasible(self.limit_set.motion(X))

    def constraints(self, X: FloatArray) -> FloatArray:
        """Dynamic constraints ``g <= 0`` of ``X`` (P, D), shape (P, C) (`LimitSet.constraints`)."""
        X = np.atleast_2d(X)
        self.evaluations += X.shape[0]
        return self.limit_set.constraints(self.limit_set.motion(X))

    def linearise(self, x: FloatArray, step: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(g, dg/dx, |d2g/dx2|)`` of the dynamic constraints at ``x`` (`LimitSet.linearise`)."""
        self.evaluations += 2 * x.size + 1
        lin = self.limit_set.linearise(x, step)
        return lin.values, lin.jacobian, lin.curvature
