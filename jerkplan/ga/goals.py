"""What "best" means in a run: one objective's best individual, or a Pareto front.

The search loop (:mod:`jerkplan.ga.search`) is the same for one objective and for several;
a goal is the part that differs (pymoo's split of algorithm, survival and termination):

- how the population is ordered for selection (`Goal.order`) and what scalar the variation
  and survival operators see (`Goal.seen`, `Goal.pool`);
- what is tracked as the run goes (the best individual ever, or the feasible front's
  hypervolume) and so when the run has stalled (`Goal.stalled_generations`);
- what the run returns (`Goal.result`).

A goal is created for one run and holds that run's state; it draws no random numbers, so it
cannot change a run's draw order.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga import pareto, ranking
from jerkplan.ga.generation import Members
from jerkplan.ga.settings import GASettings
from jerkplan.ga.types import GenerationRecord

Floats = NDArray[np.float64]
Indices = NDArray[np.intp]


@dataclass(frozen=True)
class PoolView:
    """How survival sees the parents-and-offspring pool (P + n members).

    objective (P + n,): the scalar the survival operator ranks by and the children's value
    told to the operators (``objective[P:]``); objectives (P + n, M) or None: every objective,
    for front survival; crowding (P + n,) or None: crowding distances within the pool's
    fronts, handed to a ``needs_front`` selection operator for the survivors.
    """

    objective: Floats
    objectives: Floats | None
    crowding: Floats | None


@dataclass(frozen=True)
class Found:
    """What a run returns: x (F, D) decoded by the caller from ``members``' genomes, the
    members' objectives (F, M) and violation (F, K), and whether they are feasible."""

    members: Members
    feasible: bool
    reference: Floats | None


class Goal(Protocol):
    """The part of a run that depends on the number of objectives (see the module)."""

    objectives: int

    def order(self, pop: Members) -> Indices:
        """Population indices, best first, (P,): the ranks selection sees."""
        ...

    def seen(self, pop: Members, order: Indices) -> Floats:
        """The population's scalar (P,) that the variation operators and `tell` see."""
        ...

    def pool(self, both: Members) -> PoolView:
        """How survival sees the pool of parents then offspring."""
        ...

    def offspring(self, off: Members, evaluations: int) -> None:
        """Take the generation's evaluated offspring (before survival)."""
        ...

    def record(
        self, pop: Members, order: Indices, generation: int, evaluations: int
    ) -> GenerationRecord:
        """Take the population that survived and describe the generation."""
        ...

    @property
    def stalled_generations(self) -> int: ...

    @property
    def stalled_evaluations_since(self) -> int:
        """The evaluation count when the goal last improved significantly."""
        ...

    @property
    def best_feasible_objective(self) -> float | None:
        """The best feasible objective so far (one objective only; None otherwise)."""
        ...

    def result(self, pop: Members) -> Found:
        """What the run returns, from its last population."""
        ...


class _StallCount:
    """The stall rule's record: generations without a significant improvement, and the
    evaluation count at the last one."""

    def __init__(self, evaluations: int) -> None:
        self._stalled = 0
        self._improved_at = evaluations

    @property
    def stalled_generations(self) -> int:
        return self._stalled

    @property
    def stalled_evaluations_since(self) -> int:
        return self._improved_at


class SingleObjective(_StallCount):
    """One objective: the best individual ever evaluated under Deb's rules or the penalty.

    The run stalls after generations in which no offspring beat the best by more than the
    relative ``settings.stall_tolerance`` (a violation shrinking by that fraction, or reaching
    zero, counts as progress while nothing is feasible).
    """

    objectives = 1

    def __init__(self, settings: GASettings, first: Members, evaluations: int) -> None:
        self.handling = settings.constraint_handling
        self.weight = settings.penalty_weight
        self.tolerance = settings.stall_tolerance
        super().__init__(evaluations)
        b = int(self.order(first)[0])
        self.best = first.take(np.array([b], dtype=np.intp))

    def order(self, pop: Members) -> Indices:
        return ranking.order(pop.objective, pop.total, self.handling, self.weight)

    def seen(self, pop: Members, order: Indices) -> Floats:
        return pop.objective

    def pool(self, both: Members) -> PoolView:
        return PoolView(both.objective, None, None)

    def offspring(self, off: Members, evaluations: int) -> None:
        o = int(self.order(off)[0])
        obj, cv = float(off.objective[o]), float(off.total[o])
        best_obj, best_cv = float(self.best.objective[0]), float(self.best.total[0])
        if not ranking.is_better(obj, cv, best_obj, best_cv, self.handling, self.weight):
            self._stalled += 1
            return
        improved = _significant(obj, cv, best_obj, best_cv, self.tolerance)
        self.best = off.take(np.array([o], dtype=np.intp))
        self._stalled = 0 if improved else self._stalled + 1
        self._improved_at = evaluations if improved else self._improved_at

    def record(
        self, pop: Members, order: Indices, generation: int, evaluations: int
    ) -> GenerationRecord:
        b = int(order[0])
        finite = pop.objective[np.isfinite(pop.objective)]
        return GenerationRecord(
            generation=generation,
            evaluations=evaluations,
            feasible_fraction=float(np.mean(pop.total == 0.0)),
            best_violation=float(pop.total[b]),
            front_size=int(bool(np.any(pop.total == 0.0))),
            best_objective=float(pop.objective[b]),
            mean_objective=float(finite.mean()) if finite.size else float("nan"),
        )

    @property
    def best_feasible_objective(self) -> float | None:
        return float(self.best.objective[0]) if self.best.total[0] == 0.0 else None

    def result(self, pop: Members) -> Found:
        return Found(self.best, bool(self.best.total[0] == 0.0), None)


def _significant(obj: float, cv: float, best_obj: float, best_cv: float, tol: float) -> bool:
    """Whether an improvement over the best exceeds the relative stall tolerance."""
    if best_cv > 0.0:
        return cv < best_cv * (1.0 - tol) or cv == 0.0
    return best_obj - obj > tol * max(abs(best_obj), 1e-300)


def feasible_front(objectives: Floats, total: Floats) -> Indices:
    """Indices of the feasible non-dominated points, sorted by the first objective. (F,).

    objectives: (P, M); total: (P,), the total violation (0 = feasible).
    """
    feasible = np.flatnonzero((total == 0.0) & np.all(np.isfinite(objectives), axis=1))
    if feasible.size == 0:
        return feasible.astype(np.intp)
    keep = feasible[pareto.non_dominated(objectives[feasible])]
    # one copy of duplicated points
    _, first = np.unique(objectives[keep], axis=0, return_index=True)
    keep = keep[np.sort(first)]
    return keep[np.lexsort(objectives[keep].T[::-1])].astype(np.intp)


class ParetoFront(_StallCount):
    """Several objectives: the feasible non-dominated members of the population (NSGA-II).

    Selection sees Deb's constrained domination and crowding (:func:`pareto.crowded_order`),
    so a binary tournament is NSGA-II's crowded tournament; survival sees every objective and
    the pool's crowded rank. The run stalls after generations in which the feasible front's
    hypervolume grew by at most ``settings.stall_tolerance`` (relative) over the best front
    so far; a run with no feasible front yet does not stall. Both fronts are measured against
    one reference point (the larger, per objective, of the previous reference and the nadir
    of the two fronts plus 10 % of their range), so a growing front cannot look like progress
    through a moving reference. NSGA-II's crowding does not keep the hypervolume monotone (it
    wanders by about 1e-3 of itself on a converged front), hence the best-so-far comparison.
    """

    def __init__(self, settings: GASettings, objectives: int, evaluations: int) -> None:
        super().__init__(evaluations)
        self.objectives = objectives
        self.tolerance = settings.stall_tolerance
        self.reference: Floats | None = None
        self.best: Floats | None = None  # the best front so far, (F, M)

    def order(self, pop: Members) -> Indices:
        return pareto.crowded_order(pop.objectives, pop.total)

    def seen(self, pop: Members, order: Indices) -> Floats:
        # single-objective operators see the crowded rank as the objective
        scalar = np.empty(order.shape[0])
        scalar[order] = np.arange(order.shape[0], dtype=np.float64)
        return scalar

    def pool(self, both: Members) -> PoolView:
        # the pool's fronts and crowding, once: its order, and the tournament's record
        fronts = pareto.front_ranks(both.objectives, both.total)
        crowding = pareto.crowding_distance(both.objectives, fronts)
        order = pareto.order_by_front_and_crowding(fronts, crowding)
        rank = np.empty(order.shape[0])
        rank[order] = np.arange(order.shape[0], dtype=np.float64)
        return PoolView(rank, both.objectives, crowding)

    def offspring(self, off: Members, evaluations: int) -> None:
        pass  # the front is judged on the survivors (`record`)

    def record(
        self, pop: Members, order: Indices, generation: int, evaluations: int
    ) -> GenerationRecord:
        front = feasible_front(pop.objectives, pop.total)
        return GenerationRecord(
            generation=generation,
            evaluations=evaluations,
            feasible_fraction=float(np.mean(pop.total == 0.0)),
            best_violation=float(pop.total.min()),
            hypervolume=self._update(pop.objectives[front], evaluations),
            front_size=int(front.size),
        )

    def _update(self, front: Floats, evaluations: int) -> float:
        """Take the new front (F, M); returns its hypervolume against the current reference."""
        if front.shape[0] == 0:
            if self.best is None:  # no feasible front yet: nothing to stall on
                self._stalled, self._improved_at = 0, evaluations
            else:
                self._stalled += 1
            return 0.0
        union = front if self.best is None else np.vstack([front, self.best])
        nadir, ideal = union.max(axis=0), union.min(axis=0)
        candidate = nadir + 0.1 * np.maximum(nadir - ideal, np.abs(nadir) * 1e-6 + 1e-12)
        self.reference = (
            candidate if self.reference is None else np.maximum(self.reference, candidate)
        )
        now = pareto.hypervolume(front, self.reference)
        best = 0.0 if self.best is None else pareto.hypervolume(self.best, self.reference)
        if self.best is None or now - best > self.tolerance * max(abs(best), 1e-300):
            self.best = front
            self._stalled = 0
            self._improved_at = evaluations
        else:
            self._stalled += 1
        return now

    @property
    def best_feasible_objective(self) -> float | None:
        return None

    def result(self, pop: Members) -> Found:
        front = feasible_front(pop.objectives, pop.total)
        feasible = front.size > 0
        if not feasible:
            front = np.array([int(np.argmin(pop.total))], dtype=np.intp)
        reference = self.reference
        if reference is None:
            reference = np.full(pop.objectives.shape[1], np.inf)
        return Found(pop.take(front), feasible, reference)
