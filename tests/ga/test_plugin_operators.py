"""The example plug-in's operators, by name through its installed entry points.

These were built in up to jerkplan 0.2 and moved to plugins/jerkplan-example-operators with
their tests; counts are judged as in :mod:`tests.support.operator_checks` (5 standard
deviations of a binomial).
"""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.ga import registry
from jerkplan.ga.operators.base import Context, RunInfo
from tests.support.operator_checks import (
    L,
    N,
    assert_binomial,
    check_children_in_unit_box,
    check_crossover_probability,
    check_exchanges_genes,
    check_mutation_rate_and_bounds,
    check_selection_indices,
    context,
    real_parents,
)


def test_ranking_returns_n_valid_indices() -> None:
    check_selection_indices("ranking")


def test_linear_ranking_probability_of_best() -> None:
    # Baker: P(rank 0) = s / P
    P, n, s = 20, 20000, 1.8
    op = registry.selection_op("ranking")
    idx = op(np.random.default_rng(5), np.arange(P, dtype=np.intp), n, op.settings({"pressure": s}))
    assert_binomial(int(np.sum(idx == 0)), n, s / P)


@pytest.mark.parametrize("name", ["one-point", "two-point"])
@pytest.mark.parametrize("kind", ["bits", "real"])
def test_point_crossovers_exchange_genes_position_by_position(name: str, kind: str) -> None:
    check_exchanges_genes(name, kind)


def test_one_point_swaps_exactly_one_tail() -> None:
    # parents all 0 and all 1: a crossed child is 0...0 1...1, its cut in 1..L-1
    parents = np.stack([np.zeros((N, L)), np.ones((N, L))])
    op = registry.crossover_op("one-point")
    kids = op(
        np.random.default_rng(6), parents, context(parents[0]), op.settings({"probability": 1})
    )
    cuts = kids[0].sum(axis=1)
    assert np.all(np.diff(kids[0], axis=1) >= 0)  # monotone: one tail swapped
    assert cuts.min() >= 1 and cuts.max() <= L - 1
    # the cut uniform on 1..L-1: each of the L - 1 values about N / (L - 1) times
    for c in range(1, L):
        assert_binomial(int(np.sum(cuts == c)), N, 1 / (L - 1))


@pytest.mark.parametrize("name", ["one-point", "two-point", "blend", "arithmetic"])
def test_crossover_probability_respected(name: str) -> None:
    check_crossover_probability(name)


@pytest.mark.parametrize("name", ["blend", "arithmetic"])
def test_real_crossover_keeps_children_in_unit_box(name: str) -> None:
    check_children_in_unit_box(name)


def test_arithmetic_children_sum_to_their_parents_and_lie_between_them() -> None:
    # l a + (1 - l) b and (1 - l) a + l b: the sum is a + b, each child on the segment
    rng = np.random.default_rng(7)
    parents = real_parents(rng)
    op = registry.crossover_op("arithmetic")
    kids = op(rng, parents, context(parents[0]), op.settings({"probability": 1.0}))
    np.testing.assert_allclose(kids.sum(axis=0), parents.sum(axis=0), atol=1e-15)
    lo, hi = parents.min(axis=0), parents.max(axis=0)
    assert np.all((kids >= lo - 1e-15) & (kids <= hi + 1e-15))


def test_blend_children_span_the_widened_interval_uniformly() -> None:
    # BLX-0.5 on parents 0.4 and 0.6: children uniform on [0.3, 0.7], mean 0.5, sd 0.4/sqrt(12)
    parents = np.stack([np.full((N, L), 0.4), np.full((N, L), 0.6)])
    op = registry.crossover_op("blend")
    kids = op(
        np.random.default_rng(8), parents, context(parents[0]), op.settings({"probability": 1})
    )
    assert kids.min() >= 0.3 - 1e-12 and kids.max() <= 0.7 + 1e-12
    # 2 N L draws: the mean's standard error is 0.115 / sqrt(96000) = 3.7e-4
    assert np.mean(kids) == pytest.approx(0.5, abs=5 * 3.7e-4)
    assert np.std(kids) == pytest.approx(0.4 / np.sqrt(12), rel=0.02)


def test_gaussian_rate_and_bounds() -> None:
    check_mutation_rate_and_bounds("gaussian")


def test_one_fifth_started_for_a_run_has_the_same_rate_and_bounds() -> None:
    op = registry.mutation_op("one-fifth")
    mutate = op.start(RunInfo(0, N, N, 10, "real", L, L), op.settings({"probability": 0.2}))
    rng = np.random.default_rng(9)
    g = rng.random((N, L)) ** 3
    out = mutate(rng, g, context(g))
    assert out.shape == g.shape and np.all((out >= 0.0) & (out <= 1.0))
    assert_binomial(int(np.sum(out != g)), g.size, 0.2)


def test_gaussian_sigma_anneals_to_final() -> None:
    g = np.full((N, L), 0.5)
    op = registry.mutation_op("gaussian")
    s = op.settings({"probability": 1.0, "sigma": 0.2, "sigma_final": 0.01})
    ctx = Context(population=g, ranks=np.arange(N, dtype=np.intp), progress=1.0, encoding="real")
    out = op(np.random.default_rng(0), g, ctx, s)
    # sample sd of N*L normal draws: relative standard error 1/sqrt(2 N L) ~ 0.3 %
    assert np.std(out - 0.5) == pytest.approx(0.01, rel=0.03)
