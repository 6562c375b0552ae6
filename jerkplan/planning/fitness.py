"""The GA's fitness of a problem: exact objective and normalised violations, one call each."""

from __future__ import annotations

import numpy as np

from jerkplan.ga.types import Evaluation
from jerkplan.limits import FEASIBILITY_TOLERANCE, LimitSet, Screen
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values


class ProblemFitness:
    """Callable fitness: X (P, D) -> `Evaluation`, counting the individuals it evaluates.

    Every individual is screened (the `Screen` rule: a bound from the
    samples, never below the continuous-time maximum), so what the GA calls feasible is
    feasible. The screen rejects points on a binding limit, though, such as the polished
    start seeded into the population: an individual it rejects that meets every limit at the
    samples and would improve on the best feasible objective seen so far (``best``) is judged
    by the exact rule (`LimitSet.exact_violations`) instead, so the GA's incumbent and its
    stall rule are those of the exact problem. Those are a few individuals a generation.

    Attributes:
        evaluations: individuals evaluated.
        exact_evaluations: of those, individuals judged by the exact rule too.
        best: the least objective of an individual judged feasible so far (inf before).
    """

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.limits = LimitSet(problem, Screen())
        self.data = self.limits.create_data()  # the dynamics' work arrays, kept
        self.evaluations = 0
        self.exact_evaluations = 0
        self.best = np.inf

    def __call__(self, X: FloatArray) -> Evaluation:
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        self.evaluations += X.shape[0]
        objective = objective_values(self.problem.spline, X, self.problem.objective)
        motion = self.limits.motion(X, self.data)
        violation = self.limits.violations(motion)
        # round-off on a limit that an optimum touches is no violation (as in the report)
        violation[violation <= FEASIBILITY_TOLERANCE] = 0.0
        hopeful = np.flatnonzero((violation.max(axis=1) > 0.0) & (objective < self.best))
        if hopeful.size and isinstance(self.limits.rule, Screen):
            at_samples = self.limits.grid_violations(motion.rows(hopeful)).max(axis=1)
            rows = hopeful[at_samples <= FEASIBILITY_TOLERANCE]
            if rows.size:
                self.exact_evaluations += rows.size
                exact = self.limits.exact_violations(motion, rows, self.data)
                exact[exact <= FEASIBILITY_TOLERANCE] = 0.0
                violation[rows] = exact
        feasible = violation.max(axis=1) == 0.0
        if feasible.any():
            self.best = min(self.best, float(objective[feasible].min()))
        return Evaluation(objectives=objective, violation=violation)
