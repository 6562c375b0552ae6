"""The GA's fitness of a problem: exact objective and normalised violations, one call each."""

from __future__ import annotations

import numpy as np

from jerkplan.ga.types import Evaluation
from jerkplan.limits import FEASIBILITY_TOLERANCE, LimitSet
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values


class ProblemFitness:
    """Callable fitness: X (P, D) -> `Evaluation`, counting the individuals it evaluates."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.limits = LimitSet(problem, resolution="screen")
        self.evaluations = 0

    def __call__(self, X: FloatArray) -> Evaluation:
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        self.evaluations += X.shape[0]
        objective = objective_values(self.problem.spline, X, self.problem.objective)
        violation = self.limits.violations(self.limits.motion(X))
        # round-off on a limit that an optimum touches is no violation (as in the report)
        violation[violation <= FEASIBILITY_TOLERANCE] = 0.0
        return Evaluation(objective=objective, violation=violation)
