"""Contracts of the built-in GA operators: shapes, bounds, probabilities, invariants.

Counts are judged as in :mod:`tests.support.operator_checks` (5 standard deviations of a
binomial); the plug-in's operators are tested in tests/ga/test_plugin_operators.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.ga import registry
from tests.support.operator_checks import (
    L,
    N,
    assert_binomial,
    bit_parents,
    check_children_in_unit_box,
    check_crossover_probability,
    check_exchanges_genes,
    check_mutation_rate_and_bounds,
    check_selection_indices,
    context,
    real_parents,
)

# --- selection ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["tournament", "permutation"])
def test_selection_returns_n_valid_indices(name: str) -> None:
    check_selection_indices(name)


@pytest.mark.parametrize("size", [1, 2, 5])
def test_tournament_best_wins_at_rate_of_being_drawn(size: int) -> None:
    # the best of P wins a k-tournament iff it is among the k draws: 1 - (1 - 1/P)^k
    P, n = 10, 20000
    op = registry.selection_op("tournament")
    ranks = np.random.default_rng(3).permutation(P).astype(np.intp)
    idx = op(np.random.default_rng(4), ranks, n, op.settings({"size": size}))
    assert_binomial(int(np.sum(ranks[idx] == 0)), n, 1.0 - (1.0 - 1.0 / P) ** size)


def test_tournament_winner_is_best_contestant() -> None:
    # with size == P and replacement, the winner is never worse than a random pick on average
    op = registry.selection_op("tournament")
    ranks = np.arange(8, dtype=np.intp)
    idx = op(np.random.default_rng(0), ranks, 5000, op.settings({"size": 3}))
    # P(rank >= r) = ((8 - r) / 8)^3 for the minimum of three uniform draws
    assert_binomial(int(np.sum(ranks[idx] >= 4)), 5000, (4 / 8) ** 3)


def test_permutation_selects_each_individual_once() -> None:
    op = registry.selection_op("permutation")
    idx = op(np.random.default_rng(0), np.arange(9, dtype=np.intp), 9, op.settings())
    assert sorted(idx.tolist()) == list(range(9))


# --- crossover ---------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["bits", "real"])
def test_uniform_exchanges_genes_position_by_position(kind: str) -> None:
    check_exchanges_genes("uniform", kind)


@pytest.mark.parametrize("name", ["uniform", "sbx"])
def test_crossover_probability_respected(name: str) -> None:
    check_crossover_probability(name)


def test_uniform_swaps_genes_at_the_template_rate() -> None:
    rng = np.random.default_rng(2)
    parents = real_parents(rng)
    op = registry.crossover_op("uniform")
    kids = op(rng, parents, context(parents[0]), op.settings({"probability": 1.0, "swap": 0.25}))
    assert_binomial(int(np.sum(kids[0] == parents[1])), N * L, 0.25)


def test_sbx_keeps_children_in_unit_box() -> None:
    check_children_in_unit_box("sbx")


def test_sbx_children_are_symmetric_about_parents_mean() -> None:
    # unclipped SBX children satisfy c1 + c2 = p1 + p2 (Deb and Agrawal 1995); parents in
    # the middle of the box keep clipping rare, and clipped genes are excluded.
    rng = np.random.default_rng(4)
    parents = 0.4 + 0.2 * real_parents(rng)
    op = registry.crossover_op("sbx")
    kids = op(rng, parents, context(parents[0]), op.settings({"probability": 1.0, "eta": 10}))
    inside = np.all((kids > 0.0) & (kids < 1.0), axis=0)
    np.testing.assert_allclose(kids.sum(axis=0)[inside], parents.sum(axis=0)[inside], atol=1e-12)
    assert np.mean(np.any(kids != parents, axis=0)) > 0.4  # per_variable 0.5, minus no-ops


def test_de_trial_in_box_and_takes_at_least_one_mutant_gene() -> None:
    rng = np.random.default_rng(5)
    pop = rng.random((30, L))
    op = registry.crossover_op("de")
    targets = pop[np.arange(30)][None]
    trial = op(rng, targets, context(pop), op.settings({"cr": 0.0}))
    assert trial.shape == (1, 30, L)
    assert np.all((trial >= 0.0) & (trial <= 1.0))
    # cr = 0: exactly one gene (the forced j_rand) differs from the target
    assert np.all(np.sum(trial[0] != targets[0], axis=1) == 1)


def test_de_crossover_rate_respected() -> None:
    rng = np.random.default_rng(6)
    pop = rng.random((N, L))
    op = registry.crossover_op("de")
    trial = op(rng, pop[None], context(pop), op.settings({"cr": 0.5}))
    changed = int(np.sum(trial[0] != pop))
    # each gene: taken with 0.5, or forced with 1/L; P(changed) = 0.5 + 0.5 / L
    assert_binomial(changed, N * L, 0.5 + 0.5 / L)


# --- mutation ----------------------------------------------------------------------------


def test_bit_flip_rate_respected_and_dtype_kept() -> None:
    rng = np.random.default_rng(7)
    g = bit_parents(rng)[0]
    op = registry.mutation_op("bit-flip")
    out = op(rng, g, context(g, "binary"), op.settings({"rate": 0.05}))
    assert out.dtype == np.uint8 and set(np.unique(out)) <= {0, 1}
    assert_binomial(int(np.sum(out != g)), g.size, 0.05)


def test_bit_flip_default_rate_is_one_over_length() -> None:
    rng = np.random.default_rng(8)
    g = bit_parents(rng)[0]
    op = registry.mutation_op("bit-flip")
    out = op(rng, g, context(g, "binary"), op.settings())
    assert_binomial(int(np.sum(out != g)), g.size, 1.0 / L)


def test_polynomial_mutation_rate_and_bounds() -> None:
    check_mutation_rate_and_bounds("polynomial")


# --- inversion ---------------------------------------------------------------------------


def test_inversion_preserves_multiset_of_genes() -> None:
    rng = np.random.default_rng(10)
    g = rng.random((N, L))
    op = registry.inversion_op("reverse")
    out = op(rng, g, context(g), op.settings({"probability": 1.0}))
    np.testing.assert_array_equal(np.sort(out, axis=1), np.sort(g, axis=1))


def test_inversion_reverses_one_contiguous_segment() -> None:
    rng = np.random.default_rng(11)
    g = np.tile(np.arange(L, dtype=np.float64), (500, 1))
    op = registry.inversion_op("reverse")
    out = op(rng, g, context(g), op.settings({"probability": 1.0}))
    for row in out:
        moved = np.flatnonzero(row != np.arange(L))
        if moved.size:
            i, j = moved[0], moved[-1]
            np.testing.assert_array_equal(row[i : j + 1], np.arange(L)[i : j + 1][::-1])


def test_inversion_probability_respected() -> None:
    rng = np.random.default_rng(12)
    g = np.tile(np.arange(L, dtype=np.float64), (N, 1))
    op = registry.inversion_op("reverse")
    out = op(rng, g, context(g), op.settings({"probability": 0.3}))
    # an inverted genome changes unless its two positions coincide (probability 1/L)
    assert_binomial(int(np.any(out != g, axis=1).sum()), N, 0.3 * (1.0 - 1.0 / L))
