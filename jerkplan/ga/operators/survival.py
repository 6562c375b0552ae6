"""Survival (replacement) operators: the next population from parents and offspring.

Each returns indices (P,) into the :class:`~jerkplan.ga.operators.base.Pool`, whose first P
entries are the current population and the rest the evaluated offspring; the comparison is
the run's constraint handling (Deb's rules or the static penalty).

- ``generational``: the best ``max(P - n, elitism)`` parents survive and the best offspring
  fill the rest (gap 1 and elitism 0 = the whole population replaced);
- ``plus``: the best P of parents and offspring together, (mu + lambda);
- ``parent``: each parent meets the best of its own children and is replaced unless the
  child is worse (DE's one-to-one survival); the population keeps its order.
"""

from __future__ import annotations

import numpy as np

from jerkplan.ga import ranking
from jerkplan.ga.operators.base import (
    ALL_ENCODINGS,
    Indices,
    NoSettings,
    Pool,
    SurvivalOperator,
)


def generational(rng: np.random.Generator, pool: Pool, settings: NoSettings) -> Indices:
    """Kept parents best first, then the best offspring. Shape (P,)."""
    P = pool.size
    n_off = pool.objective.shape[0] - P
    n_keep = min(P, max(P - n_off, pool.elitism))
    keep = pool.order(np.arange(P, dtype=np.intp))[:n_keep]
    new = pool.order(np.arange(P, P + n_off, dtype=np.intp))[: P - n_keep]
    return np.concatenate([keep, new]).astype(np.intp)


def plus(rng: np.random.Generator, pool: Pool, settings: NoSettings) -> Indices:
    """The best P of parents and offspring, best first. Shape (P,)."""
    return pool.order()[: pool.size]


def parent(rng: np.random.Generator, pool: Pool, settings: NoSettings) -> Indices:
    """Member i, or the best of its children if that child is not worse. Shape (P,)."""
    P = pool.size
    n_off = pool.objective.shape[0] - P
    off_order = pool.order(np.arange(P, P + n_off, dtype=np.intp)) - P
    parents, first = np.unique(pool.lineage[off_order], return_index=True)
    kids = off_order[first]
    wins = ranking.not_worse(
        pool.objective[P + kids],
        pool.violation[P + kids],
        pool.objective[parents],
        pool.violation[parents],
        pool.constraint_handling,
        pool.penalty_weight,
    )
    out = np.arange(P, dtype=np.intp)
    out[parents[wins]] = P + kids[wins]
    return out


OPERATORS = (
    SurvivalOperator(
        name="generational",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=generational,
        description="offspring replace all but the elite parents",
    ),
    SurvivalOperator(
        name="plus",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=plus,
        description="best of parents and offspring together, (mu + lambda)",
    ),
    SurvivalOperator(
        name="parent",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=parent,
        description="each child replaces its own parent unless worse",
    ),
)
