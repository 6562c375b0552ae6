"""Exact judgement of candidate knots: the objective and whether every limit is met."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from jerkplan.limits import JudgementCache, Limit, LimitSet, Linearisation
from jerkplan.local.budget import UNLIMITED, Budget
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values


class BudgetSpentError(Exception):
    """A judgement would exceed the judge's `Budget`; the local step stops with its best."""


class Judge:
    """Exact objective and feasibility of P candidates in one vectorised call, counted.

    Every call first charges its trajectories to ``budget`` and raises `BudgetSpentError`, having
    computed nothing, when they would exceed it (or its deadline has passed); a call with
    ``force`` (the judgement of a starting point) is counted but never refused.

    Args:
        cache: the run's cold judgements (`JudgementCache`), shared with its other steps.

    Attributes:
        evaluations: candidates judged so far, linearisations included.
        budget: what the judge may spend in all.
        data: the limit set's work state, kept from one judgement to the next (warm starts).
        on_improvement: told ``(objective, evaluations)`` each time the local step using this
            judge accepts a better feasible point (`improved`), or None.
    """

    def __init__(
        self,
        problem: Problem,
        limit_set: LimitSet,
        budget: Budget = UNLIMITED,
        on_improvement: Callable[[float, int], None] | None = None,
        cache: JudgementCache | None = None,
    ) -> None:
        self.problem = problem
        self.limit_set = limit_set
        self.data = limit_set.create_data(cache)
        self.budget = budget
        self.on_improvement = on_improvement
        self.evaluations = 0

    def improved(self, objective: float) -> None:
        """A better feasible point of ``objective`` was accepted: tell `on_improvement`."""
        if self.on_improvement is not None:
            self.on_improvement(objective, self.evaluations)

    def _charge(self, count: int, force: bool = False) -> None:
        if not force and not self.budget.allows(self.evaluations, count):
            raise BudgetSpentError
        self.evaluations += count

    def __call__(self, X: FloatArray, force: bool = False) -> tuple[FloatArray, NDArray[np.bool_]]:
        """Objectives, shape (P,), and feasibility, shape (P,), of ``X``, shape (P, D)."""
        X = np.atleast_2d(X)
        self._charge(X.shape[0], force)
        objective = objective_values(self.problem.spline, X, self.problem.objective)
        return objective, self.limit_set.feasible(self.limit_set.motion(X, self.data))

    def constraints(self, X: FloatArray) -> FloatArray:
        """Dynamic constraints ``g <= 0`` of ``X`` (P, D), shape (P, C) (`LimitSet.constraints`)."""
        X = np.atleast_2d(X)
        self._charge(X.shape[0])
        return self.limit_set.constraints(self.limit_set.motion(X, self.data))

    def repeated(self, x: FloatArray) -> NDArray[np.bool_]:
        """Which dynamic constraints of ``x`` (D,) restate another (`LimitSet.repeated`), (C,).

        Reads the motion `constraints` just computed for ``x`` (no evaluation is charged).
        """
        motion = self.limit_set.motion(x[None, :], self.data)
        return np.asarray(self.limit_set.repeated(motion)[0], dtype=bool)

    def merit(self, X: FloatArray, force: bool = False) -> FloatArray:
        """Largest normalised constraint over every set limit, shape (P,); <= 0 is met.

        ``merit <= FEASIBILITY_TOLERANCE`` is exactly `LimitSet.feasible`; -inf when no
        limit is set.
        """
        X = np.atleast_2d(X)
        self._charge(X.shape[0], force)
        g = self.limit_set.constraints(self.limit_set.motion(X, self.data), self.limit_set.active)
        if g.shape[1] == 0:
            return np.full(X.shape[0], -np.inf)
        return np.asarray(g.max(axis=1))

    def linearise(
        self, x: FloatArray, step: float, limits: tuple[Limit, ...] | None = None
    ) -> Linearisation:
        """Linearisation of the constraints of ``limits`` (default: the dynamic ones) at ``x``.

        `LimitSet.linearise`: ``2 D + 1`` trajectories, all counted.
        """
        self._charge(2 * x.size + 1)
        return self.limit_set.linearise(x, step, limits, self.data)
