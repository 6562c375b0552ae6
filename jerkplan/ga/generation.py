"""The steps of a generation: evaluate a batch, breed offspring, survive, tell operators.

The search loop (:mod:`jerkplan.ga.search`) strings these together for one objective or a
front; what differs between the two is the run's `~jerkplan.ga.goals.Goal`. Here are the
population record, the evaluation of a batch (decode, one fitness call, shape checks, NaN ->
inf, counting), the step from ranks to offspring genomes, the survival call and the outcome
told to every operator.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga import pareto, ranking, registry
from jerkplan.ga.encoding import Encoding
from jerkplan.ga.operators.base import Context, FrontRecord, Outcome, Pool
from jerkplan.ga.settings import GASettings
from jerkplan.ga.startup import RunStart

Floats = NDArray[np.float64]


@dataclass
class Members:
    """Individuals with their fitness.

    genomes: (P, L); objectives: (P, M), every one minimised, NaN -> inf (M = 1 for one
    objective); violation: (P, K), >= 0, NaN -> inf; total: (P,), the sum of
    ``violation`` over its kinds.
    """

    genomes: NDArray[Any]
    objectives: Floats
    violation: Floats
    total: Floats

    @property
    def objective(self) -> Floats:
        """The first objective, (P,): the single-objective engine's objective."""
        return self.objectives[:, 0]

    def take(self, idx: NDArray[np.intp]) -> Members:
        """The members at ``idx`` (shape (n,)), in that order."""
        return Members(
            self.genomes[idx], self.objectives[idx], self.violation[idx], self.total[idx]
        )

    @staticmethod
    def concat(a: Members, b: Members) -> Members:
        """``a``'s members, then ``b``'s."""
        return Members(
            np.concatenate([a.genomes, b.genomes]),
            np.concatenate([a.objectives, b.objectives]),
            np.concatenate([a.violation, b.violation]),
            np.concatenate([a.total, b.total]),
        )


Unpack = Callable[[Any, int], tuple[Floats, Floats]]
"""Turns a fitness's return value for n decision vectors into (objectives (n, M), violation
(n, K)) as arrays, raising ValueError on a shape that is neither."""


class Evaluator:
    """Decodes genomes, calls the fitness once per batch, checks shapes, counts evaluations.

    fitness: maps X (n, D) to the engine's evaluation record; unpack: reads that record (see
    :data:`Unpack`). The number of violation kinds must stay the same from batch to batch.
    """

    def __init__(
        self, fitness: Callable[[Floats], Any], unpack: Unpack, encoding: Encoding
    ) -> None:
        self.fitness = fitness
        self.unpack = unpack
        self.encoding = encoding
        self.count = 0
        self.kinds: int | None = None

    def __call__(self, genomes: NDArray[Any]) -> Members:
        X = self.encoding.decode(genomes)
        n = X.shape[0]
        F, viol = self.unpack(self.fitness(X), n)
        if self.kinds is None:
            self.kinds = viol.shape[1]
        elif viol.shape[1] != self.kinds:
            raise ValueError(
                f"fitness returned {viol.shape[1]} violation kinds, earlier {self.kinds}"
            )
        self.count += n
        F, viol, total = ranking.clean(F, viol)
        return Members(genomes, F, viol, total)


@dataclass(frozen=True)
class Brood:
    """One generation's offspring before evaluation.

    ranks: (P,), 0 = best, the population's ranks that selection saw; parents: (n_parents,
    matings), population indices of each mating's parents; lineage: (n,), the parent each
    child descends from; genomes: (n, L), the children after crossover, mutation, inversion.
    """

    ranks: NDArray[np.intp]
    parents: NDArray[np.intp]
    lineage: NDArray[np.intp]
    genomes: NDArray[Any]


def front_record(pop: Members, crowding: Floats | None = None) -> FrontRecord:
    """The population's :class:`FrontRecord` for a ``needs_front`` selection operator.

    crowding (P,): the engine's crowding distances; default, each member's within its front
    of ``pop`` under constrained domination (objectives, total violation).
    """
    if crowding is None:
        fronts = pareto.front_ranks(pop.objectives, pop.total)
        crowding = pareto.crowding_distance(pop.objectives, fronts)
    return FrontRecord(pop.objectives, pop.total, crowding)


def breed(
    rng: np.random.Generator,
    start: RunStart,
    settings: GASettings,
    encoding: Encoding,
    pop: Members,
    order: NDArray[np.intp],
    objective: Floats,
    generation: int,
    crowding: Floats | None = None,
) -> Brood:
    """Select parents by the ranks of ``order`` (indices best first, (P,)), recombine, mutate
    and invert; variation operators see ``objective`` (P,) as the population's objective.

    A ``needs_front`` selection operator also gets the :func:`front_record` of ``pop`` with
    ``crowding`` (P,) (computed from ``pop`` when None); no other operator is affected."""
    P = order.shape[0]
    cx_op = registry.crossover_op(settings.crossover.name)
    ranks = np.empty(P, dtype=np.intp)
    ranks[order] = np.arange(P, dtype=np.intp)
    wanted = start.matings * cx_op.n_parents
    if start.select_needs_front:
        idx = start.select(rng, ranks, wanted, front_record(pop, crowding))
    else:
        idx = start.select(rng, ranks, wanted)
    mates = idx.reshape(cx_op.n_parents, start.matings)
    # the parent each child descends from: child c of a mating from its parent c
    lineage = mates[np.minimum(np.arange(cx_op.n_children), cx_op.n_parents - 1)]
    lineage = lineage.T.reshape(-1)[: settings.offspring]
    ctx = Context(
        population=pop.genomes,
        ranks=ranks,
        progress=generation / max(settings.generations - 1, 1),
        encoding=settings.encoding,
        objective=objective,
        violation=pop.total,
        parents=mates,
        lineage=lineage,
        generation=generation,
    )
    children = start.cross(rng, pop.genomes[mates], ctx)
    kids = children.transpose(1, 0, 2).reshape(-1, encoding.length)[: settings.offspring]
    kids = start.invert(rng, start.mutate(rng, kids, ctx), ctx)
    return Brood(ranks, mates, lineage, np.ascontiguousarray(kids))


UNIQUE_ROUNDS = 100
"""Breeding rounds :func:`breed_unique` tries before it accepts repeated children."""


def _unseen(seen: NDArray[Any], candidates: NDArray[Any]) -> NDArray[np.bool_]:
    """Whether each candidate (n, L) equals no row of ``seen`` (m, L) and no earlier candidate."""
    rows = np.concatenate([seen, candidates])
    _, first = np.unique(rows, axis=0, return_index=True)
    fresh = np.zeros(rows.shape[0], dtype=np.bool_)
    fresh[first] = True
    return fresh[seen.shape[0] :]


def breed_unique(
    rng: np.random.Generator,
    start: RunStart,
    settings: GASettings,
    encoding: Encoding,
    pop: Members,
    order: NDArray[np.intp],
    objective: Floats,
    generation: int,
    crowding: Floats | None = None,
) -> Brood:
    """:func:`breed` without repeated genomes: children equal to a member of the population or
    to an earlier child are dropped and more are bred in their place (``eliminate_duplicates``).

    Up to :data:`UNIQUE_ROUNDS` rounds of breeding; if the offspring are still short then, the
    last round's repeated children fill the gap, so a generation always costs
    ``settings.offspring`` evaluations. ``parents`` holds every round's matings.
    """
    n = settings.offspring
    first = breed(rng, start, settings, encoding, pop, order, objective, generation, crowding)
    fresh = _unseen(pop.genomes, first.genomes)
    genomes, lineage, parents = [first.genomes[fresh]], [first.lineage[fresh]], [first.parents]
    kept, last, rounds = int(fresh.sum()), first, 1
    while kept < n and rounds < UNIQUE_ROUNDS:
        last = breed(rng, start, settings, encoding, pop, order, objective, generation, crowding)
        fresh = _unseen(np.concatenate([pop.genomes, *genomes]), last.genomes)
        genomes.append(last.genomes[fresh])
        lineage.append(last.lineage[fresh])
        parents.append(last.parents)
        kept += int(fresh.sum())
        rounds += 1
    if kept < n:
        genomes.append(last.genomes)
        lineage.append(last.lineage)
    return Brood(
        first.ranks,
        np.concatenate(parents, axis=1),
        np.concatenate(lineage)[:n],
        np.ascontiguousarray(np.concatenate(genomes)[:n]),
    )


def survive(
    rng: np.random.Generator,
    start: RunStart,
    settings: GASettings,
    both: Members,
    brood: Brood,
    objective: Floats,
    objectives: Floats | None = None,
) -> NDArray[np.intp]:
    """Indices into ``both`` (population then offspring) of the next population, (P,).

    objective (P + n,): the scalar the survival operator ranks by (the objective itself, or a
    front run's crowded rank); objectives (P + n, M): every objective, for front survival.
    """
    pool = Pool(
        genomes=both.genomes,
        objective=objective,
        violation=both.total,
        lineage=brood.lineage,
        size=settings.population,
        constraint_handling=settings.constraint_handling,
        penalty_weight=settings.penalty_weight,
        elitism=settings.elitism,
        objectives=objectives,
    )
    survivors: NDArray[np.intp] = start.survive(rng, pool)
    return survivors


def tell_operators(
    rng: np.random.Generator,
    start: RunStart,
    settings: GASettings,
    generation: int,
    pop: Members,
    objective: Floats,
    brood: Brood,
    off: Members,
    child_objective: Floats,
    survivors: NDArray[np.intp],
) -> None:
    """Tell every operator instance the generation's :class:`Outcome` (after survival).

    objective (P,) and child_objective (n,): the scalar the operators saw for the population
    and see for the children (the objective itself, or a front run's crowded rank).
    """
    outcome = Outcome(
        generation=generation,
        population=pop.genomes,
        objective=objective,
        violation=pop.total,
        parents=brood.parents,
        lineage=brood.lineage,
        children=off.genomes,
        child_objective=child_objective,
        child_violation=off.total,
        survivors=survivors,
        constraint_handling=settings.constraint_handling,
        penalty_weight=settings.penalty_weight,
    )
    for instance in start.instances:
        instance.tell(rng, outcome)
