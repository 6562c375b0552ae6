"""The operators only the benchmarks use (bench/operators.py), on hand-worked cases.

``shade``: SHADE 2013's memory update (the weighted arithmetic mean of CR, where
``lshade`` takes the Lehmer mean) by hand, and a run. ``shuffled-tournament``: its
contestants are two permutations and the smaller rank wins. ``dominance-tournament`` (Deb's
reference code): with a population of two every tournament is member 0 against member 1,
so the winner follows from the rules alone: constrained domination (feasible over
infeasible, smaller violation, Pareto), then the larger crowding distance whatever the
fronts, then a fair coin.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from bench.operators import SHADE, SHADESettings
from jerkplan.ga import Evaluation, GASettings, registry, run_ga
from jerkplan.ga.operators.base import FrontRecord, NoSettings
from jerkplan.ga.operators.lshade import improvement
from tests.ga.test_tournament import check_front_run_repeats, check_winners_on_three
from tests.support.ga_runs import POP, outcome, real_run


def shade(memory: int = 2) -> SHADE:
    return SHADE(real_run(), SHADESettings(memory=memory))


def test_memory_update_by_hand_feasible_trials() -> None:
    s = shade()
    s.f, s.cr = np.array([0.5, 0.8, 0.3, 0.9]), np.array([0.1, 0.9, 0.5, 0.7])
    # trials 0 and 1 improve by 3 and 1; trial 2 is worse; trial 3 ties (replaces its
    # target under parent survival, but is no success)
    s.tell(
        np.random.default_rng(0), outcome([10] * 4, [0] * 4, [7, 9, 12, 10], [0] * 4, [4, 5, 2, 7])
    )
    # w = (3/4, 1/4): M_CR = 0.75 * 0.1 + 0.25 * 0.9; M_F = sum w F^2 / sum w F
    assert s.m_cr[0] == pytest.approx(0.3, abs=1e-15)
    assert s.m_f[0] == pytest.approx((0.75 * 0.25 + 0.25 * 0.64) / (0.75 * 0.5 + 0.25 * 0.8))
    assert s.m_f[0] == pytest.approx(0.6043478260869565)
    assert s.m_cr[1] == 0.5 and s.m_f[1] == 0.5 and s.k == 1
    np.testing.assert_array_equal(s.archive, POP[[0, 1]])  # the targets replaced by successes


def test_memory_update_by_hand_with_a_win_on_violation_and_slot_cycling() -> None:
    s = shade()
    s.k = 1
    s.f, s.cr = np.array([0.6, 0.2, 0.9, 0.9]), np.array([1.0, 0.0, 0.5, 0.5])
    # trial 0 wins on violation (0.5 -> 0.2) despite a worse objective: |delta f| = 0.3;
    # trial 1 feasible, objective 1 -> 0.5: 0.5; trial 2 worse; trial 3 equal: no success
    out = outcome([1] * 4, [0.5, 0, 0, 0.2], [5, 0.5, 2, 1], [0.2, 0, 0, 0.2], [4, 5, 2, 7])
    np.testing.assert_allclose(improvement(out)[:2], [0.3, 0.5])
    s.tell(np.random.default_rng(0), out)
    w = np.array([0.3, 0.5]) / 0.8
    assert s.m_cr[1] == pytest.approx(w[0] * 1.0 + w[1] * 0.0)
    assert s.m_f[1] == pytest.approx((w[0] * 0.36 + w[1] * 0.04) / (w[0] * 0.6 + w[1] * 0.2))
    assert s.m_f[1] == pytest.approx(0.16 / 0.35)
    assert s.k == 0  # H = 2: the slot index wraps
    assert s.m_f[0] == 0.5 and s.m_cr[0] == 0.5


def sphere(X: NDArray[np.float64]) -> Evaluation:
    return Evaluation(np.sum((X - 0.3) ** 2, axis=1), np.maximum(0.5 - X[:, :1], 0.0))


def test_shade_solves_the_constrained_sphere_and_repeats_exactly() -> None:
    s = GASettings.model_validate(
        {
            "population": 30,
            "generations": 200,
            "selection": "permutation",
            "crossover": "shade",
            "replacement": "parent",
        }
    )
    assert registry.crossover_op("shade").stateful
    a = run_ga(sphere, -np.ones(5), 2.0 * np.ones(5), s, seed=1)
    b = run_ga(sphere, -np.ones(5), 2.0 * np.ones(5), s, seed=1)
    assert a.feasible and a.best_objective == pytest.approx(0.04, abs=1e-6)
    np.testing.assert_array_equal(a.history.mean_objective, b.history.mean_objective)
    assert s.resolved()["crossover"] == {
        "name": "shade",
        "memory": None,
        "initial_f": 0.5,
        "initial_cr": 0.5,
        "p_max": 0.2,
        "archive": 1.0,
    }


def test_shuffled_tournament_enters_everyone_twice_and_the_better_wins() -> None:
    op = registry.selection_op("shuffled-tournament")
    rng = np.random.default_rng(3)
    ranks = rng.permutation(10).astype(np.intp)
    # reproduce the draw to see the contestants: two permutations, consecutive pairs
    twin = np.random.default_rng(3)
    twin.permutation(10)
    order = np.concatenate([twin.permutation(10), twin.permutation(10)])
    winners = op(rng, ranks, 10, op.settings())
    a, b = order[0::2], order[1::2]
    assert np.array_equal(winners, np.where(ranks[a] <= ranks[b], a, b))
    assert np.all(np.bincount(order, minlength=10) == 2)  # every individual, twice


N = 50


def dominance(*args: object) -> np.ndarray:
    """The registered ``dominance-tournament`` called with ``args``."""
    out: np.ndarray = registry.selection_op("dominance-tournament")(*args)
    return out


def _winners(
    objectives: list[list[float]],
    violation: list[float],
    crowding: list[float],
    seed: int = 0,
    ranks: list[int] | None = None,
) -> np.ndarray:
    front = FrontRecord(np.array(objectives), np.array(violation), np.array(crowding))
    r = np.array(ranks if ranks is not None else range(len(violation)), dtype=np.intp)
    out: np.ndarray = dominance(np.random.default_rng(seed), r, N, front, NoSettings())
    return out


def test_the_dominating_contestant_wins_whatever_the_crowding() -> None:
    # member 1 dominates member 0 (1 <= 2, 1 < 3) though 0 is far less crowded
    got = _winners([[2.0, 3.0], [1.0, 3.0]], [0.0, 0.0], [np.inf, 0.1], ranks=[1, 0])
    assert np.all(got == 1)


def test_neither_dominates_crowding_decides_even_across_fronts() -> None:
    # member 0 is ranked first (front 0), member 1 ranked last and in a later front of the
    # population, but 0 does not dominate 1 ((1, 4) against (2, 3)): the larger crowding wins
    got = _winners([[1.0, 4.0], [2.0, 3.0]], [0.0, 0.0], [0.5, 2.0], ranks=[0, 1])
    assert np.all(got == 1)
    got = _winners([[1.0, 4.0], [2.0, 3.0]], [0.0, 0.0], [2.0, 0.5], ranks=[1, 0])
    assert np.all(got == 0)


def test_equal_crowding_is_a_coin_and_both_outcomes_occur() -> None:
    # neither dominates, both crowding distances inf: each tournament a fair coin
    counts = [
        np.bincount(
            _winners([[1.0, 4.0], [2.0, 3.0]], [0.0, 0.0], [np.inf, np.inf], seed=s), minlength=2
        )
        for s in range(20)
    ]
    total = np.sum(counts, axis=0)
    assert total[0] > 0 and total[1] > 0
    # 1000 fair coins: within 5 standard deviations (5 * sqrt(1000) / 2 = 79) of 500
    assert abs(int(total[0]) - 500) < 79
    assert all(c[0] > 0 and c[1] > 0 for c in counts[:5])


@pytest.mark.parametrize(
    ("objectives", "violation", "crowding", "winner"),
    [
        # feasible beats infeasible, though the infeasible one is better in every objective
        ([[5.0, 5.0], [1.0, 1.0]], [0.0, 0.3], [0.0, np.inf], 0),
        # both infeasible: the smaller violation wins, objectives and crowding aside
        ([[1.0, 1.0], [5.0, 5.0]], [0.4, 0.1], [np.inf, 0.0], 1),
        # equal violation, both infeasible: neither dominates, crowding decides
        ([[1.0, 1.0], [5.0, 5.0]], [0.2, 0.2], [0.1, 0.7], 1),
    ],
)
def test_constrained_cases(
    objectives: list[list[float]], violation: list[float], crowding: list[float], winner: int
) -> None:
    assert np.all(_winners(objectives, violation, crowding) == winner)


def test_pairs_are_two_permutations_and_the_record_is_read_only() -> None:
    # 6 members, 6 tournaments: the contestants are two permutations, so each member enters
    # exactly twice; with one member dominating all others, it wins both of its tournaments
    F = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 1.0], [1.5, 1.5], [3.0, 0.5], [0.5, 3.0]])
    front = FrontRecord(F, np.zeros(6), np.ones(6))
    with pytest.raises(ValueError):
        front.objectives[0, 0] = 9.0
    for seed in range(10):
        ranks = np.arange(6, dtype=np.intp)
        got = dominance(np.random.default_rng(seed), ranks, 6, front, NoSettings())
        assert np.count_nonzero(got == 0) == 2


def test_dominance_tournament_in_a_front_run_same_seed_gives_same_bytes() -> None:
    assert registry.selection_op("dominance-tournament").needs_front
    check_front_run_repeats("dominance-tournament")


def test_domination_before_crowding_whatever_the_fronts() -> None:
    # 1 dominates 2 (it wins though 2 is less crowded); 0 and 2 are mutually non-dominated,
    # so crowding decides although 2 is in a later front
    check_winners_on_three("dominance-tournament", {(0, 1): 1, (0, 2): 2, (1, 2): 1})


def test_mates_of_the_dominating_member_and_the_earlier_pairing() -> None:
    # as tests/ga/test_tournament.py's crowded case: member 0 dominates all; the reference
    # code's pairing never mates it with itself, shuffled-tournament's (k with n/2 + k) does
    # on some of 40 seeds
    F = np.array([[0.0, 0.0]] + [[1.0 + i, 8.0 - i] for i in range(7)])
    front = FrontRecord(F, np.zeros(8), np.ones(8))
    ranks = np.arange(8, dtype=np.intp)
    shuffled = registry.selection_op("shuffled-tournament")
    selfed_before = 0
    for seed in range(40):
        mates = dominance(np.random.default_rng(seed), ranks, 8, front, NoSettings())
        assert np.count_nonzero(mates == 0) == 2
        assert not np.any((mates[:4] == 0) & (mates[4:] == 0))
        old = shuffled(np.random.default_rng(seed), ranks, 8, NoSettings()).reshape(2, 4)
        selfed_before += int(np.any((old[0] == 0) & (old[1] == 0)))
    assert selfed_before > 0
