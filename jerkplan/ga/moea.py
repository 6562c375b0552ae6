"""The multi-objective GA: the engine's generation with a front in place of a best individual.

A generation: order the population by Deb's constrained domination and crowding
(:func:`jerkplan.ga.pareto.crowded_order`; the selection operators see those ranks, so a
binary tournament is NSGA-II's crowded tournament; a ``needs_front`` operator also gets the
members' objectives, violations and crowding distances, the crowding as computed within the
fronts of the parents-and-offspring pool that survival cut, as in Deb's reference code),
select, recombine, mutate, invert, evaluate the offspring, then the survival operator
(``nsga2`` for fronts) picks the next population from parents and offspring, reading every
objective from ``Pool.objectives``.
The operators are the registry's, started afresh per run, with one Generator per run.

Stop rules for a front: the generation limit, or the hypervolume's stall: ``stall_generations``
generations in a row (or ``stall_evaluations`` evaluations) in which the feasible front's
hypervolume grew by at most ``stall_tolerance`` (relative) over the best front so far; a run
with no feasible front yet does not stall. Both are measured against one
reference point (the larger, per objective, of the previous reference and the nadir of the
two fronts plus 10 % of their range), so a growing front cannot look like progress through
a moving reference. The run returns the final population's feasible non-dominated points (or, when
none is feasible, its least-violating point).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga import pareto
from jerkplan.ga.encoding import Encoding
from jerkplan.ga.generation import (
    Evaluator,
    Members,
    breed,
    breed_unique,
    survive,
    tell_operators,
)
from jerkplan.ga.settings import GASettings
from jerkplan.ga.startup import start_run
from jerkplan.ga.types import StopReason

Floats = NDArray[np.float64]


@dataclass(frozen=True)
class FrontEvaluation:
    """The fitness of a population in a multi-objective run.

    objectives: shape (P, M), every one minimised. violation: shape (P, K), >= 0, as in
    :class:`~jerkplan.ga.types.Evaluation`.
    """

    objectives: Floats
    violation: Floats


FrontFitness = Callable[[Floats], FrontEvaluation]
"""Maps decision vectors X, shape (P, D), to a :class:`FrontEvaluation`."""


@dataclass(frozen=True)
class FrontGenerationStats:
    """One generation of a front run (``on_generation``'s argument and the history's rows).

    hypervolume: of the feasible front against that generation's reference point (0 when
    nothing is feasible); front_size: feasible non-dominated members of the population.
    """

    generation: int
    evaluations: int
    hypervolume: float
    front_size: int
    feasible_fraction: float
    best_violation: float


@dataclass(frozen=True)
class FrontResult:
    """Outcome of :func:`run_front_ga`.

    x: shape (F, D), the final population's feasible non-dominated points, sorted by the
        first objective (one least-violating point when none is feasible).
    objectives: shape (F, M). violation: shape (F, K). feasible: whether ``x`` is a
        feasible front. reference: shape (M,), the last generation's reference point.
    """

    x: Floats
    objectives: Floats
    violation: Floats
    feasible: bool
    history: tuple[FrontGenerationStats, ...]
    evaluations: int
    generations_run: int
    stop_reason: StopReason
    seed: int
    reference: Floats


def _unpack(ev: FrontEvaluation, n: int) -> tuple[Floats, Floats]:
    """The objectives (n, M) and violation (n, K) of a fitness's FrontEvaluation."""
    F = np.asarray(ev.objectives, dtype=np.float64)
    viol = np.asarray(ev.violation, dtype=np.float64)
    if F.ndim != 2 or F.shape[0] != n or viol.ndim != 2 or viol.shape[0] != n:
        raise ValueError(
            f"fitness returned objectives {F.shape} and violation {viol.shape}, "
            f"expected ({n}, M) and ({n}, K)"
        )
    return F, viol


def feasible_front(objectives: Floats, total: Floats) -> NDArray[np.intp]:
    """Indices of the feasible non-dominated points, sorted by the first objective. (F,)."""
    feasible = np.flatnonzero((total == 0.0) & np.all(np.isfinite(objectives), axis=1))
    if feasible.size == 0:
        return feasible.astype(np.intp)
    keep = feasible[pareto.non_dominated(objectives[feasible])]
    # one copy of duplicated points
    _, first = np.unique(objectives[keep], axis=0, return_index=True)
    keep = keep[np.sort(first)]
    return keep[np.lexsort(objectives[keep].T[::-1])].astype(np.intp)


class _HypervolumeStall:
    """Consecutive generations in which no front beat the best one's hypervolume by ``tolerance``.

    NSGA-II's crowding does not keep the hypervolume monotone (it wanders by about 1e-3 of
    itself on a converged front), so each front is compared with the best front so far, both
    against the current reference point.
    """

    def __init__(self, tolerance: float) -> None:
        self.tolerance = tolerance
        self.reference: Floats | None = None
        self.best: Floats | None = None
        self.stalled = 0
        self.improved_at = 0  # evaluations when the best front was last replaced

    def update(self, front: Floats, evaluations: int) -> float:
        """Take the new front (F, M), reached after ``evaluations`` evaluations; returns its
        hypervolume against the current reference."""
        if front.shape[0] == 0:
            if self.best is None:  # no feasible front yet: nothing to stall on
                self.stalled, self.improved_at = 0, evaluations
            else:
                self.stalled += 1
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
            self.stalled = 0
            self.improved_at = evaluations
        else:
            self.stalled += 1
        return now


def run_front_ga(
    fitness: FrontFitness,
    lower: Floats,
    upper: Floats,
    settings: GASettings,
    *,
    seed: int,
    initial: Floats | None = None,
    on_generation: Callable[[FrontGenerationStats], None] | None = None,
) -> FrontResult:
    """Approximate the Pareto front of ``fitness`` over the box [lower, upper] (each (D,)).

    initial: shape (k, D), k <= population, placed first in the initial population (clipped
        to the box). A KeyboardInterrupt after the initial population was evaluated ends the
        run with the front so far and ``stop_reason="interrupted"``; before, it propagates.
    """
    encoding = Encoding(settings.encoding, np.asarray(lower), np.asarray(upper), settings.bits)
    rng = np.random.default_rng(seed)
    P = settings.population
    start = start_run(settings, encoding, rng, seed, initial)
    evaluate = Evaluator(fitness, _unpack, encoding)
    pop = evaluate(start.genomes)
    stall = _HypervolumeStall(settings.stall_tolerance)
    history: list[FrontGenerationStats] = []
    stop: StopReason = "generations"
    generation = 1

    def record() -> None:
        front = feasible_front(pop.objectives, pop.total)
        hv = stall.update(pop.objectives[front], evaluate.count)
        history.append(
            FrontGenerationStats(
                generation=generation,
                evaluations=evaluate.count,
                hypervolume=hv,
                front_size=int(front.size),
                feasible_fraction=float(np.mean(pop.total == 0.0)),
                best_violation=float(pop.total.min()),
            )
        )
        if on_generation is not None:
            on_generation(history[-1])

    crowding: Floats | None = None  # the survivors' crowding in the last pool (needs_front)
    try:
        order = pareto.crowded_order(pop.objectives, pop.total)
        record()
        while True:
            if settings.stall_reached(stall.stalled, evaluate.count - stall.improved_at):
                stop = "stall"
                break
            if generation >= settings.generations:
                stop = "generations"
                break
            # single-objective operators see the crowded rank as the objective
            scalar = np.empty(P)
            scalar[order] = np.arange(P, dtype=np.float64)
            make = breed_unique if settings.eliminate_duplicates else breed
            brood = make(rng, start, settings, encoding, pop, order, scalar, generation, crowding)
            off = evaluate(brood.genomes)
            both = Members.concat(pop, off)
            # the pool's fronts and crowding, once: its order, and the tournament's record
            both_fronts = pareto.front_ranks(both.objectives, both.total)
            both_crowding = pareto.crowding_distance(both.objectives, both_fronts)
            both_order = pareto.order_by_front_and_crowding(both_fronts, both_crowding)
            both_rank = np.empty(both_order.shape[0])
            both_rank[both_order] = np.arange(both_order.shape[0], dtype=np.float64)
            survivors = survive(rng, start, settings, both, brood, both_rank, both.objectives)
            generation += 1
            tell_operators(
                rng, start, settings, generation, pop, scalar, brood, off, both_rank[P:], survivors
            )
            if start.select_needs_front:
                crowding = both_crowding[survivors]
            pop = both.take(survivors)
            order = pareto.crowded_order(pop.objectives, pop.total)
            record()
    except KeyboardInterrupt:
        stop = "interrupted"

    front = feasible_front(pop.objectives, pop.total)
    feasible = front.size > 0
    if not feasible:
        front = np.array([int(np.argmin(pop.total))], dtype=np.intp)
    X = encoding.decode(pop.genomes[front])
    return FrontResult(
        x=X,
        objectives=pop.objectives[front],
        violation=pop.violation[front],
        feasible=feasible,
        history=tuple(history),
        evaluations=evaluate.count,
        generations_run=len(history),
        stop_reason=stop,
        seed=seed,
        reference=stall.reference
        if stall.reference is not None
        else np.full(pop.objectives.shape[1], np.inf),
    )
