"""L-SHADE's adaptation (Tanabe and Fukunaga 2014): memory, terminal CR, archive, sampling,
and the DE pieces it draws with (F, CR, donors, the improvement that weighs a success)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.typing import NDArray

from jerkplan.ga import Evaluation, GASettings, registry, run_ga
from jerkplan.ga.operators.base import Context
from jerkplan.ga.operators.lshade import (
    LSHADE,
    LSHADESettings,
    donors,
    draw_cr,
    draw_f,
    improvement,
    lehmer_mean,
    weights,
)
from jerkplan.ga.presets import PRESETS
from tests.support.ga_runs import POP, outcome, real_run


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


def test_penalty_improvement_is_the_penalised_decrease() -> None:
    base = outcome([1] * 4, [0.1] * 4, [0.5] * 4, [0] * 4, [4, 5, 6, 7])
    out = dataclasses.replace(base, constraint_handling="penalty", penalty_weight=10.0)
    np.testing.assert_allclose(improvement(out), 1.5)  # (1 + 10 * 0.1) - 0.5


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


def test_f_is_positive_truncated_cauchy_and_cr_a_clipped_normal() -> None:
    rng = np.random.default_rng(2)
    n = 40000
    f = draw_f(rng, np.full(n, 0.5))
    assert np.all((f > 0.0) & (f <= 1.0))
    # P(F = 1) = P(C > 5 | C > -5) for a standard Cauchy C (location 0.5, scale 0.1)
    p1 = (0.5 - np.arctan(5.0) / np.pi) / (0.5 + np.arctan(5.0) / np.pi)
    k = int(np.sum(f == 1.0))
    assert abs(k - n * p1) <= 5 * np.sqrt(n * p1 * (1 - p1))
    # its median: the conditional CDF of C > -5 at one half
    q = (1.0 + 0.5 - np.arctan(5.0) / np.pi) / 2.0
    assert np.median(f) == pytest.approx(0.5 + 0.1 * np.tan(np.pi * (q - 0.5)), abs=0.004)
    cr = draw_cr(rng, np.full(n, 0.5))
    assert np.all((cr >= 0.0) & (cr <= 1.0))
    assert np.mean(cr) == pytest.approx(0.5, abs=0.003) and np.std(cr) == pytest.approx(
        0.1, rel=0.03
    )
    assert np.all(draw_cr(rng, np.full(100, 0.98)) <= 1.0)


def test_donors_are_distinct_from_each_other_and_the_target() -> None:
    rng = np.random.default_rng(3)
    n, P, union = 60000, 7, 10
    t = rng.integers(0, P, size=n).astype(np.intp)
    r1, r2 = donors(rng, t, P, union)
    assert np.all((r1 >= 0) & (r1 < P) & (r2 >= 0) & (r2 < union))
    assert np.all((r1 != t) & (r2 != t) & (r2 != r1))
    # uniform over what is allowed: for target 0, r1 on 1..6 and r2 on the other 8 values
    counts = np.bincount(r1[t == 0], minlength=P)[1:]
    m = (t == 0).sum()
    assert np.all(np.abs(counts - m / 6) <= 5 * np.sqrt(m / 6))
    c2 = np.bincount(r2[(t == 0) & (r1 == 1)], minlength=union)
    assert c2[0] == c2[1] == 0 and np.ptp(c2[2:]) <= 5 * np.sqrt(c2[2:].mean())


def test_trials_stay_in_the_box_and_remember_f_and_cr() -> None:
    s = lshade(memory=4)
    rng = np.random.default_rng(4)
    pop = rng.random((4, 2))
    ctx = Context(pop, np.arange(4, dtype=np.intp), 0.0, "real", parents=np.arange(4)[None, :])
    trial = s(rng, pop[None], ctx)
    assert trial.shape == (1, 4, 2) and np.all((trial >= 0) & (trial <= 1))
    assert s.f.shape == s.cr.shape == (4,)
    assert np.all(np.sum(trial[0] != pop, axis=1) >= 1)  # j_rand forces one mutant gene
    with pytest.raises(ValueError, match="lshade needs the targets"):
        s(rng, pop[None], Context(pop, np.arange(4, dtype=np.intp), 0.0, "real"))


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
