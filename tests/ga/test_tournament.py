"""NSGA-II's mating selection ``crowded-tournament``, on hand-worked cases.

The paper's crowded comparison: the lower front, then the larger crowding, then the lower
index; cases of three members replay the pairs from the same seed. It mates the winners of
consecutive tournaments (Deb's reference code) and reads each survivor's crowding within its
front of the parents-and-offspring pool, before survival cut that front (the paper's main
loop). The same cases for bench's ``dominance-tournament`` are in tests/bench/test_operators.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.ga import GASettings, registry
from jerkplan.ga.operators.base import (
    ALL_ENCODINGS,
    Context,
    FrontRecord,
    Genome,
    Indices,
    MutationOperator,
    NoSettings,
    SelectionOperator,
)
from jerkplan.ga.operators.nsga2 import consecutive_pairs
from jerkplan.ga.search import run_ga
from jerkplan.ga.types import Evaluation


def zdt1(X: np.ndarray) -> Evaluation:
    f1 = X[:, 0]
    g = 1.0 + 9.0 * X[:, 1:].mean(axis=1)
    return Evaluation(
        np.stack([f1, g * (1.0 - np.sqrt(f1 / g))], axis=1), np.maximum(0.2 - X[:, 1:2], 0.0)
    )


def check_front_run_repeats(selection: str) -> None:
    """Two front runs with this mating selection and one seed: the same bytes; another seed
    differs."""
    settings = GASettings.model_validate(
        {"preset": "nsga2", "population": 20, "generations": 15, "selection": selection}
    )
    assert registry.selection_op(selection).needs_front
    runs = [run_ga(zdt1, np.zeros(5), np.ones(5), settings, objectives=2, seed=4) for _ in range(2)]
    assert runs[0].objectives.tobytes() == runs[1].objectives.tobytes()
    assert runs[0].x.tobytes() == runs[1].x.tobytes()
    other = run_ga(zdt1, np.zeros(5), np.ones(5), settings, objectives=2, seed=5)
    assert other.x.tobytes() != runs[0].x.tobytes()


def test_in_a_front_run_same_seed_gives_same_bytes() -> None:
    check_front_run_repeats("crowded-tournament")


def tournament_winners(op_name: str, front: FrontRecord, seed: int, n: int) -> list[int]:
    """Each tournament's winner in tournament order (the operator's output un-paired)."""
    P = front.violation.shape[0]
    got = registry.selection_op(op_name)(
        np.random.default_rng(seed), np.arange(P, dtype=np.intp), n, front, NoSettings()
    )
    half = n // 2
    winners = np.empty(n, dtype=np.intp)
    winners[0::2], winners[1::2] = got[:half], got[half:]
    return [int(w) for w in winners]


def pairs(seed: int) -> list[tuple[int, int]]:
    """The 6 tournaments' contestants (smaller first) among 3 members: the operators' first
    draws from ``default_rng(seed)``, consecutive entries of 4 permutations of 0..2."""
    rng = np.random.default_rng(seed)
    order = [int(i) for i in np.concatenate([rng.permutation(3) for _ in range(4)])]
    return [(min(a, b), max(a, b)) for a, b in zip(order[0::2], order[1::2], strict=True)]


# three members: 0 = (1, 4) and 1 = (2, 3) in front 0; 2 = (2.5, 3.5), dominated by 1 only,
# in front 1. Crowding (as a record may carry it) 0: 0.1, 1: 1.0, 2: 5.0.
THREE = FrontRecord(
    np.array([[1.0, 4.0], [2.0, 3.0], [2.5, 3.5]]), np.zeros(3), np.array([0.1, 1.0, 5.0])
)


def check_winners_on_three(op_name: str, winner: dict[tuple[int, int], int]) -> None:
    """Over seeds 0-4 each tournament among THREE is won as ``winner`` says of its pair."""
    for seed in range(5):
        expected = [winner[(a, b)] if a != b else a for a, b in pairs(seed)]
        assert tournament_winners(op_name, THREE, seed, 6) == expected


def test_front_before_crowding_in_the_crowded_comparison() -> None:
    # front first (2 is in front 1, so it loses to 0 though less crowded), then crowding
    check_winners_on_three("crowded-tournament", {(0, 1): 1, (0, 2): 0, (1, 2): 1})


def test_crowded_comparison_puts_the_feasible_front_first_and_ties_go_to_the_lower_index() -> None:
    # 0 infeasible (better objectives, larger crowding), 1 and 2 feasible, mutually
    # non-dominated, equal crowding: 0 loses to both; 1 beats 2 on index
    front = FrontRecord(
        np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 1.0]]),
        np.array([0.5, 0.0, 0.0]),
        np.array([np.inf, 1.0, 1.0]),
    )
    winner = {(0, 1): 1, (0, 2): 2, (1, 2): 1}
    for seed in range(5):
        expected = [winner[(a, b)] if a != b else a for a, b in pairs(seed)]
        assert tournament_winners("crowded-tournament", front, seed, 6) == expected


def test_consecutive_pairs_feeds_the_engine_tournaments_2k_and_2k_plus_1() -> None:
    winners = np.array([10, 11, 12, 13, 14, 15], dtype=np.intp)  # winner of tournament k
    got = consecutive_pairs(winners)
    assert got.tolist() == [10, 12, 14, 11, 13, 15]
    # the engine (generation.breed) mates column k of idx.reshape(n_parents, matings)
    assert got.reshape(2, 3).T.tolist() == [[10, 11], [12, 13], [14, 15]]
    odd = np.array([3, 1, 2], dtype=np.intp)
    assert consecutive_pairs(odd).tolist() == [3, 1, 2]


def test_a_dominating_member_never_mates_with_itself() -> None:
    # P = 8, 8 tournaments: tournaments 0-3 from one shuffle, 4-7 from the other. Member 0
    # dominates all and wins both its tournaments, one per shuffle; consecutive tournaments
    # (2k, 2k + 1) are of one shuffle and hold 4 distinct members, so it never mates with
    # itself. The same winners mated as winner k with winner n/2 + k (the nsga2 preset's
    # earlier pairing) do whenever it sits in tournament k of both shuffles: 1 in 4 seeds,
    # so some of 40.
    F = np.array([[0.0, 0.0]] + [[1.0 + i, 8.0 - i] for i in range(7)])
    front = FrontRecord(F, np.zeros(8), np.ones(8))
    op = registry.selection_op("crowded-tournament")
    selfed_otherwise = 0
    for seed in range(40):
        mates = op(np.random.default_rng(seed), np.arange(8), 8, front, NoSettings()).reshape(2, 4)
        assert np.count_nonzero(mates == 0) == 2
        assert not np.any((mates[0] == 0) & (mates[1] == 0))
        winners = np.array(tournament_winners("crowded-tournament", front, seed, 8))
        selfed_otherwise += int(np.any((winners[:4] == 0) & (winners[4:] == 0)))
    assert selfed_otherwise > 0


RECORDS: list[FrontRecord] = []


def _spy(
    rng: np.random.Generator, ranks: Indices, n: int, front: FrontRecord, settings: NoSettings
) -> Indices:
    RECORDS.append(front)
    return np.arange(n, dtype=np.intp) % ranks.shape[0]


CHILDREN = np.array([[0.1, 0.6], [0.2, 0.5], [0.6, 0.1]])  # genomes: the unit box


def _fixed_children(
    rng: np.random.Generator, genomes: Genome, context: Context, settings: NoSettings
) -> Genome:
    return CHILDREN.copy()


def test_the_tournament_reads_the_crowding_of_the_pool_before_the_cut() -> None:
    # F = 10 x on [0, 1]^2. Population F (0, 10), (10, 0), (10, 10); the offspring are set
    # to F (1, 6), (2, 5), (6, 1). The pool's front 0 is all but (10, 10); ranges 10 and 10.
    # Crowding: the ends inf; (1, 6): (2 - 0)/10 + (10 - 5)/10 = 0.7; (2, 5): 5/10 + 5/10
    # = 1.0; (6, 1): (10 - 2)/10 + (5 - 0)/10 = 1.3. Survival keeps the ends and (6, 1),
    # which the next tournament sees with 1.3, not the 2.0 of the survivors alone.
    registry.register(
        SelectionOperator(
            name="front-spy",
            settings_model=NoSettings,
            encodings=ALL_ENCODINGS,
            function=_spy,
            needs_front=True,
        ),
        replace=True,
    )
    registry.register(
        MutationOperator(
            name="fixed-children",
            settings_model=NoSettings,
            encodings=ALL_ENCODINGS,
            function=_fixed_children,
        ),
        replace=True,
    )
    RECORDS.clear()
    try:
        settings = GASettings.model_validate(
            {
                "preset": "nsga2",
                "population": 3,
                "generations": 3,
                "selection": "front-spy",
                "crossover": {"name": "sbx", "probability": 0.0},
                "mutation": "fixed-children",
                "eliminate_duplicates": False,
            }
        )
        start = np.array([[0.0, 1.0], [1.0, 0.0], [1.0, 1.0]])
        run_ga(
            lambda X: Evaluation(10.0 * X, np.zeros((X.shape[0], 1))),
            np.zeros(2),
            np.ones(2),
            settings,
            objectives=2,
            seed=0,
            initial=start,
        )
    finally:
        registry.unregister("selection", "front-spy")
        registry.unregister("mutation", "fixed-children")
    assert len(RECORDS) == 2  # generations 1 and 2 bred
    # generation 1: the initial population's own fronts, (10, 10) alone in front 1: all inf
    first, second = RECORDS
    np.testing.assert_array_equal(first.objectives, 10.0 * start)
    assert np.all(np.isinf(first.crowding))
    # generation 2: the survivors, best first, with the pool's crowding
    np.testing.assert_allclose(second.objectives, [[0, 10], [10, 0], [6, 1]], atol=1e-12)
    assert np.isinf(second.crowding[:2]).all()
    assert second.crowding[2] == pytest.approx(1.3, abs=1e-12)
    np.testing.assert_array_equal(second.violation, np.zeros(3))
