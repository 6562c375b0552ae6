"""L-SHADE's adaptation (Tanabe and Fukunaga 2014): memory, terminal CR, archive, sampling."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from jerkplan.ga import Evaluation, GASettings, registry, run_ga
from jerkplan.ga.operators.base import Context
from jerkplan.ga.operators.lshade import LSHADE, LSHADESettings, lehmer_mean, weights
from jerkplan.ga.presets import PRESETS
from tests.ga_shade_test import POP, outcome, real_run


def lshade(memory: int = 2, population: int = 4, length: int = 2, **kw: float) -> LSHADE:
    return LSHADE(real_run(length, population), LSHADESettings(memory=memory, **kw))  # type: ignore[arg-type]


def test_memory_update_by_hand_is_the_weighted_lehmer_mean_of_f_and_cr() -> None:
    s = lshade()
    s.f, s.cr = np.array([0.5, 0.8, 0.3, 0.9]), np.array([0.1, 0.9, 0.5, 0.7])
    # trials 0 and 1 improve by 3 and 1 (w = 3/4, 1/4); trial 2 is worse; trial 3 ties
    # (it replaces its target under parent survival but is no success)
    s.tell(
        np.random.default_rng(0), outcome([10] * 4, [0] * 4, [7, 9, 12, 10], [0] * 4, [4, 5, 2, 7])
    )
    # M_CR = (0.75 * 0.1^2 + 0.25 * 0.9^2) / (0.75 * 0.1 + 0.25 * 0.9) = 0.21 / 0.3
    # (SHADE 2013's arithmetic mean would give 0.3)
    assert s.m_cr[0] == pytest.approx(0.7, abs=1e-15)
    # M_F = (0.75 * 0.25 + 0.25 * 0.64) / (0.75 * 0.5 + 0.25 * 0.8) = 0.3475 / 0.575
    assert s.m_f[0] == pytest.approx(0.6043478260869565, abs=1e-15)
    assert s.m_cr[1] == 0.5 and s.m_f[1] == 0.5 and s.k == 1
    np.testing.assert_array_equal(s.archive, POP[[0, 1]])  # the targets replaced by successes


def test_a_win_on_violation_weighs_by_the_violation_decrease_and_slots_cycle() -> None:
    s = lshade()
    s.k = 1
    s.f, s.cr = np.array([0.6, 0.2, 0.9, 0.9]), np.array([1.0, 0.5, 0.5, 0.5])
    # trial 0 wins on violation (0.5 -> 0.2): |delta| 0.3; trial 1 feasible 1 -> 0.5: 0.5
    s.tell(
        np.random.default_rng(0),
        outcome([1] * 4, [0.5, 0, 0, 0.2], [5, 0.5, 2, 1], [0.2, 0, 0, 0.2], [4, 5, 2, 7]),
    )
    w0, w1 = 0.3 / 0.8, 0.5 / 0.8
    assert s.m_cr[1] == pytest.approx((w0 * 1.0 + w1 * 0.25) / (w0 * 1.0 + w1 * 0.5))
    assert s.m_f[1] == pytest.approx((w0 * 0.36 + w1 * 0.04) / (w0 * 0.6 + w1 * 0.2))
    assert s.k == 0 and s.m_f[0] == 0.5 and s.m_cr[0] == 0.5  # H = 2: the index wraps


def test_terminal_cr_when_every_successful_cr_is_zero_and_it_stays_terminal() -> None:
    s = lshade(memory=1)
    s.f, s.cr = np.array([0.5, 0.7, 0.5, 0.5]), np.array([0.0, 0.0, 0.9, 0.9])
    s.tell(
        np.random.default_rng(0), outcome([10] * 4, [0] * 4, [7, 9, 12, 12], [0] * 4, [4, 5, 2, 3])
    )
    assert np.isnan(s.m_cr[0])  # max S_CR = 0: the terminal value
    assert s.m_f[0] == pytest.approx((0.75 * 0.25 + 0.25 * 0.49) / (0.75 * 0.5 + 0.25 * 0.7))
    # a terminal slot stays terminal, even after successes with CR > 0
    s.f, s.cr = np.full(4, 0.5), np.full(4, 0.9)
    s.tell(
        np.random.default_rng(0), outcome([10] * 4, [0] * 4, [1, 2, 3, 4], [0] * 4, [4, 5, 6, 7])
    )
    assert np.isnan(s.m_cr[0])
    # and its targets draw CR = 0: only the forced gene j_rand mutates
    rng = np.random.default_rng(5)
    pop = rng.random((4, 6))
    big = lshade(memory=1, length=6)
    big.m_cr[:] = np.nan
    ctx = Context(pop, np.arange(4, dtype=np.intp), 0.0, "real", parents=np.arange(4)[None, :])
    for _ in range(20):
        trial = big(rng, pop[None], ctx)[0]
        assert np.all(big.cr == 0.0)
        assert np.all(np.sum(trial != pop, axis=1) <= 1)


def test_no_success_leaves_memory_slot_and_archive_alone() -> None:
    s = lshade()
    s.f, s.cr = np.full(4, 0.7), np.full(4, 0.7)
    s.tell(np.random.default_rng(0), outcome([1] * 4, [0] * 4, [2] * 4, [0] * 4, [0, 1, 2, 3]))
    assert s.k == 0 and np.all(s.m_f == 0.5) and np.all(s.m_cr == 0.5)
    assert s.archive.shape == (0, 2)


def test_archive_capacity_is_round_of_rate_times_population() -> None:
    s = lshade(archive=1.4)  # round(1.4 * 4) = 6
    s.f, s.cr = np.full(4, 0.5), np.full(4, 0.5)
    rng = np.random.default_rng(1)
    s.tell(rng, outcome([10] * 4, [0] * 4, [1, 2, 3, 4], [0] * 4, [4, 5, 6, 7]))
    assert s.archive.shape == (4, 2)
    s.tell(rng, outcome([10] * 4, [0] * 4, [1, 2, 3, 40], [0] * 4, [4, 5, 6, 3]))
    assert s.archive.shape == (6, 2)  # 7 replaced targets, one dropped at random
    assert all(any(np.array_equal(row, p) for p in POP) for row in s.archive)


def test_weights_and_lehmer_mean() -> None:
    np.testing.assert_allclose(weights(np.array([3.0, 1.0])), [0.75, 0.25])
    np.testing.assert_array_equal(weights(np.array([np.inf, 2.0, np.inf])), [0.5, 0.0, 0.5])
    np.testing.assert_array_equal(weights(np.array([0.0, 0.0])), [0.5, 0.5])
    # Lehmer mean of equal values is that value; it exceeds the arithmetic mean otherwise
    assert lehmer_mean(np.array([0.4, 0.4]), np.array([0.3, 0.7])) == pytest.approx(0.4)
    rng = np.random.default_rng(6)
    for _ in range(50):
        v, w = rng.random(5) + 0.01, rng.random(5)
        w /= w.sum()
        assert lehmer_mean(v, w) >= float(np.sum(w * v)) - 1e-15


def test_pbest_comes_from_the_best_two_at_p_011() -> None:
    # P = 10: max(2, round(0.11 * 10)) = 2. Individuals 0 and 1 (ranks 0, 1, the set B) sit
    # at 1, the rest at 0; with one gene (always the forced j_rand), the trial of a target at 0 is
    # F (x_pbest + x_r1 - x_r2) (clipped to 0 below): strictly positive in every gene when
    # x_pbest = 1 unless r1 is not in B and r2 is, so with probability
    # (2/9)(7/8) + (7/9)(6/8) + (2/9)(1/8) = 58/72 (r1 from the 9 others, r2 from the 8 left).
    # Were pbest uniform over the population it would be 14/72 + 0.2 * 44/72 = 0.317.
    rng = np.random.default_rng(7)
    P, L = 10, 1
    pop = np.zeros((P, L))
    pop[:2] = 1.0
    s = lshade(memory=1, population=P, length=L, archive=0.0)
    ranks = np.arange(P, dtype=np.intp)
    ctx = Context(pop, ranks, 0.0, "real", parents=np.arange(P)[None, :])
    positive, trials = 0, 0
    for _ in range(200):
        rows = s(rng, pop[None], ctx)[0][2:]
        assert np.all(rows >= 0.0)
        positive += int(np.sum(np.all(rows > 0.0, axis=1)))
        trials += rows.shape[0]
    p = 58 / 72
    assert abs(positive / trials - p) <= 5 * np.sqrt(p * (1 - p) / trials)


def sphere(X: NDArray[np.float64]) -> Evaluation:
    return Evaluation(np.sum((X - 0.3) ** 2, axis=1), np.maximum(0.5 - X[:, :1], 0.0))


def test_default_preset_is_lshade_and_solves_the_constrained_sphere_exactly_again() -> None:
    assert PRESETS["default"]["crossover"]["name"] == "lshade"
    assert registry.crossover_op("lshade").stateful
    s = GASettings.model_validate({"population": 30, "generations": 200})
    assert s.selection.name == "permutation" and s.replacement.name == "parent"
    a = run_ga(sphere, -np.ones(5), 2.0 * np.ones(5), s, seed=1)
    b = run_ga(sphere, -np.ones(5), 2.0 * np.ones(5), s, seed=1)
    # optimum x = (0.5, 0.3, 0.3, 0.3, 0.3) on the constraint x_0 >= 0.5: f = 0.04
    assert a.feasible and a.best_objective == pytest.approx(0.04, abs=1e-6)
    np.testing.assert_array_equal(a.history.mean_objective, b.history.mean_objective)
    np.testing.assert_array_equal(a.best_x, b.best_x)
