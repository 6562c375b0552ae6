"""NSGA-II (Deb, Pratap, Agarwal and Meyarivan 2002): its survival and its mating selection.

Selection ``crowded-tournament``: binary tournaments whose contestants are consecutive pairs
of random permutations of the population (as Deb's reference code does: every individual
enters exactly two tournaments per generation of P parents), judged by the paper's crowded
comparison (the lower front, then the larger crowding distance; then the lower index). The
winners of consecutive tournaments are mated, as in that code's ``selection``. It reads the
engine's ``FrontRecord`` (``needs_front``): in a front run, each survivor's crowding within
its front of the parents-and-offspring pool, before survival cut that front (Deb et al.
2002's main loop), and it judges by constrained domination whatever ``constraint_handling``.
(bench/operators.py holds the two matings bench_pareto compares it with: the preset's
earlier one and the reference code's tournament by domination.)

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
    FrontRecord,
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


def contestants(rng: np.random.Generator, P: int, n: int) -> tuple[Indices, Indices]:
    """The n pairs (a, b), each (n,): consecutive entries of random permutations of 0..P-1."""
    needed = 2 * n
    perms = -(-needed // P)
    order = np.concatenate([rng.permutation(P) for _ in range(perms)])[:needed]
    return order[0::2], order[1::2]


def crowded_tournament(
    rng: np.random.Generator, ranks: Indices, n: int, front: FrontRecord, settings: NoSettings
) -> Indices:
    """n winners of crowded-comparison tournaments over two-permutation pairs, shape (n,).

    The lower constrained-domination front wins, then the larger crowding distance of the
    record (in a front run, the pool's, before the cut), then the lower population index
    (deterministic, as ``crowded_order``). The winners of tournaments 2k and 2k + 1 are
    mated (:func:`consecutive_pairs`).
    """
    P = ranks.shape[0]
    if P == 1:
        return np.zeros(n, dtype=np.intp)
    a, b = contestants(rng, P, n)
    fronts = pareto.front_ranks(front.objectives, front.violation)
    order = np.lexsort((np.arange(P), -front.crowding, fronts))
    place = np.empty(P, dtype=np.intp)
    place[order] = np.arange(P, dtype=np.intp)
    return consecutive_pairs(np.where(place[a] <= place[b], a, b).astype(np.intp))


def consecutive_pairs(winners: Indices) -> Indices:
    """The winners (n,) of tournaments 0..n-1 reordered so the engine mates 2k with 2k + 1.

    The engine mates selected parents k and n/2 + k of a two-parent crossover (``breed``
    reshapes them to (2, n/2)); Deb's reference code mates the winners of consecutive
    tournaments of one shuffle. Returning the even-numbered tournaments' winners, then the
    odd-numbered ones', gives the reference code's pairs (an odd n is returned as it is).
    """
    if winners.shape[0] % 2:
        return winners
    return np.concatenate([winners[0::2], winners[1::2]])


OPERATORS: tuple[SelectionOperator[NoSettings] | SurvivalOperator[NoSettings], ...] = (
    SelectionOperator(
        name="crowded-tournament",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=crowded_tournament,
        needs_front=True,
        description="two-permutation binary tournaments by the crowded comparison on the "
        "crowding of parents and offspring (Deb et al. 2002's main loop), Deb's code's pairs",
    ),
    SurvivalOperator(
        name="nsga2",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=nsga2,
        description="NSGA-II: non-dominated fronts of parents and offspring, cut by crowding",
    ),
)
