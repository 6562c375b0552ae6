"""NSGA-II (Deb, Pratap, Agarwal and Meyarivan 2002): its survival and its mating selection.

Selection ``shuffled-tournament``: binary tournaments whose contestants are consecutive
pairs of random permutations of the population (as Deb's reference code does: every
individual enters exactly two tournaments per generation of P parents), the smaller rank
winning; in a front run the rank is the crowded-comparison order, so this is NSGA-II's
crowded tournament selection.

Survival ``nsga2``:
The next population is the best P of parents and offspring together under Deb's
constrained domination (:mod:`jerkplan.ga.pareto`): whole non-dominated fronts in turn, the
front that does not fit cut by crowding distance. In a multi-objective run it reads every
objective from ``pool.objectives``; in a single-objective run (``objectives`` None) the one
objective, where it reduces to (mu + lambda) under Deb's feasibility rules. Under the static
penalty the penalty is added to every objective and the violation is not used otherwise.
"""

from __future__ import annotations

import numpy as np

from jerkplan.ga import pareto
from jerkplan.ga.operators.base import (
    ALL_ENCODINGS,
    Floats,
    Indices,
    NoSettings,
    Pool,
    SelectionOperator,
    SurvivalOperator,
)


def pool_objectives(pool: Pool) -> tuple[Floats, Floats | None]:
    """(objectives (P + n, M), violation (P + n,) or None) as the pool's handling compares them."""
    F = pool.objectives if pool.objectives is not None else pool.objective[:, None]
    if pool.constraint_handling == "penalty":
        with np.errstate(invalid="ignore", over="ignore"):
            return F + pool.penalty_weight * pool.violation[:, None], None
    return F, pool.violation


def nsga2(rng: np.random.Generator, pool: Pool, settings: NoSettings) -> Indices:
    """The P best by front then crowding distance, best first. Shape (P,)."""
    F, cv = pool_objectives(pool)
    return pareto.nsga2_select(F, cv, pool.size)


def shuffled_tournament(
    rng: np.random.Generator, ranks: Indices, n: int, settings: NoSettings
) -> Indices:
    """n winners of binary tournaments between consecutive entries of random permutations."""
    P = ranks.shape[0]
    if P == 1:
        return np.zeros(n, dtype=np.intp)
    needed = 2 * n
    perms = -(-needed // P)
    order = np.concatenate([rng.permutation(P) for _ in range(perms)])[:needed]
    a, b = order[0::2], order[1::2]
    return np.where(ranks[a] <= ranks[b], a, b).astype(np.intp)


OPERATORS: tuple[SelectionOperator[NoSettings] | SurvivalOperator[NoSettings], ...] = (
    SelectionOperator(
        name="shuffled-tournament",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=shuffled_tournament,
        description="binary tournaments over two random permutations (NSGA-II's mating)",
    ),
    SurvivalOperator(
        name="nsga2",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=nsga2,
        description="NSGA-II: non-dominated fronts of parents and offspring, cut by crowding",
    ),
)
