"""Contract checks shared by the tests of built-in and plug-in GA operators, by name.

Probabilities are checked on counts over many independent draws: a count k of n Bernoulli(p)
trials must satisfy |k - n p| <= 5 sqrt(n p (1 - p)); a correct operator fails this with
probability below 1e-6 (normal approximation, n p >= 100 everywhere it is used).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga import registry
from jerkplan.ga.encoding import EncodingName
from jerkplan.ga.operators.base import Context

N = 4000  # matings / genomes per probability test
L = 12


def assert_binomial(count: int, n: int, p: float) -> None:
    sd = np.sqrt(n * p * (1.0 - p))
    assert abs(count - n * p) <= 5.0 * sd + 1e-9, (
        f"{count} of {n}, expected {n * p:.1f} +- {5 * sd:.1f}"
    )


def context(
    pop: NDArray[np.float64] | NDArray[np.uint8], encoding: EncodingName = "real"
) -> Context:
    P = pop.shape[0]
    return Context(
        population=pop, ranks=np.arange(P, dtype=np.intp), progress=0.5, encoding=encoding
    )


def real_parents(rng: np.random.Generator, n: int = N) -> NDArray[np.float64]:
    return rng.random((2, n, L))


def bit_parents(rng: np.random.Generator, n: int = N) -> NDArray[np.uint8]:
    return rng.integers(0, 2, size=(2, n, L), dtype=np.uint8)


def check_selection_indices(name: str) -> None:
    """77 parents from 30 ranks: shape (77,), every index a member."""
    op = registry.selection_op(name)
    ranks = np.random.default_rng(0).permutation(30).astype(np.intp)
    idx = op(np.random.default_rng(1), ranks, 77, op.settings())
    assert idx.shape == (77,)
    assert idx.min() >= 0 and idx.max() < 30


def check_exchanges_genes(name: str, kind: str) -> None:
    """At each position the two children hold the two parents' genes, in some order."""
    rng = np.random.default_rng(0)
    parents = bit_parents(rng) if kind == "bits" else real_parents(rng)
    op = registry.crossover_op(name)
    kids = op(rng, parents, context(parents[0]), op.settings())
    assert kids.shape == parents.shape and kids.dtype == parents.dtype
    same = (kids[0] == parents[0]) & (kids[1] == parents[1])
    swapped = (kids[0] == parents[1]) & (kids[1] == parents[0])
    assert np.all(same | swapped)


def check_crossover_probability(name: str) -> None:
    """With probability 0.3 about 30 % of the matings change (none more, few fewer)."""
    rng = np.random.default_rng(1)
    parents = real_parents(rng)
    op = registry.crossover_op(name)
    p = 0.3
    kids = op(rng, parents, context(parents[0]), op.settings({"probability": p}))
    changed = np.any(kids != parents, axis=(0, 2))
    # a crossed mating can still leave both children equal to their parents (two-point with
    # i == j, one-point never; uniform with an empty template, SBX with no active gene):
    # only the upper bound is exact, the lower one allows for those events.
    assert int(changed.sum()) <= N * p + 5 * np.sqrt(N * p * (1 - p))
    assert int(changed.sum()) >= N * p * 0.75


def check_children_in_unit_box(name: str) -> None:
    """Parents crowded near the lower bound: every child gene stays in [0, 1]."""
    rng = np.random.default_rng(3)
    parents = real_parents(rng) ** 4
    op = registry.crossover_op(name)
    kids = op(rng, parents, context(parents[0]), op.settings({"probability": 1.0}))
    assert kids.shape == parents.shape
    assert np.all((kids >= 0.0) & (kids <= 1.0))


def check_mutation_rate_and_bounds(name: str) -> None:
    """Per-gene probability 0.2: that share of genes changes, every gene stays in [0, 1]."""
    rng = np.random.default_rng(9)
    g = rng.random((N, L)) ** 3
    op = registry.mutation_op(name)
    out = op(rng, g, context(g), op.settings({"probability": 0.2}))
    assert out.shape == g.shape and out.dtype == np.float64
    assert np.all((out >= 0.0) & (out <= 1.0))
    # a selected gene changes with probability 1 (continuous steps) unless clipped onto itself
    assert_binomial(int(np.sum(out != g)), g.size, 0.2)
