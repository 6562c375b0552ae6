"""Pareto machinery against hand-worked sets and brute-force references over seeded random sets."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from jerkplan.ga import pareto

# -- brute-force references: plain loops over pairs, written from the definitions -------------


def _dominates(a: np.ndarray, b: np.ndarray, ca: float = 0.0, cb: float = 0.0) -> bool:
    if ca <= 0.0 and cb > 0.0:
        return True
    if ca > 0.0 and cb > 0.0:
        return ca < cb
    if ca > 0.0:
        return False
    return bool(
        all(x <= y for x, y in zip(a, b, strict=True))
        and any(x < y for x, y in zip(a, b, strict=True))
    )


def _reference_ranks(F: np.ndarray, cv: np.ndarray | None = None) -> list[int]:
    """Peel fronts by checking every pair: O(n^2) per front."""
    n = len(F)
    c = np.zeros(n) if cv is None else cv
    rank = [-1] * n
    left = set(range(n))
    front = 0
    while left:
        now = [i for i in left if not any(_dominates(F[j], F[i], c[j], c[i]) for j in left)]
        for i in now:
            rank[i] = front
        left -= set(now)
        front += 1
    return rank


def _reference_crowding(F: np.ndarray, rank: list[int]) -> np.ndarray:
    n, M = F.shape
    d = np.zeros(n)
    for r in set(rank):
        members = [i for i in range(n) if rank[i] == r]
        for m in range(M):
            s = sorted(members, key=lambda i: (F[i, m], i))
            lo, hi = F[s[0], m], F[s[-1], m]
            d[s[0]] = d[s[-1]] = np.inf
            for k in range(1, len(s) - 1):
                if hi > lo:
                    d[s[k]] += (F[s[k + 1], m] - F[s[k - 1], m]) / (hi - lo)
    return d


def _cell_count_hypervolume(F: np.ndarray, ref: np.ndarray) -> int:
    """Integer points: count the unit cells [c, c+1)^M dominated by some point, cell by cell."""
    count = 0
    for cell in itertools.product(*(range(int(r)) for r in ref)):
        if any(all(p[k] <= cell[k] for k in range(len(ref))) for p in F):
            count += 1
    return count


# -- hand-worked sets ---------------------------------------------------------------------------


def test_fronts_of_a_hand_worked_set() -> None:
    # (1,4) (2,2) (4,1) are mutually non-dominated; (3,3) is dominated by (2,2) only;
    # (4,4) by all of the first three and (3,3); (2,2) duplicated is not dominated by its copy
    F = np.array([[1, 4], [2, 2], [4, 1], [3, 3], [4, 4], [2, 2]], dtype=float)
    assert pareto.front_ranks(F).tolist() == [0, 0, 0, 1, 2, 0]
    assert pareto.non_dominated(F).tolist() == [True, True, True, False, False, True]


def test_crowding_of_a_hand_worked_front() -> None:
    # one front of four points on f1 + f2 = 4: ranges 3 and 3
    F = np.array([[0.0, 4.0], [1.0, 3.0], [3.0, 1.0], [4.0, 0.0]])
    d = pareto.crowding_distance(F)
    # point (1,3): neighbours (0,4) and (3,1): (3-0)/4 + (4-1)/4 = 1.5; point (3,1) the same
    assert d[0] == np.inf and d[3] == np.inf
    assert d[1] == pytest.approx(1.5) and d[2] == pytest.approx(1.5)


def test_constrained_domination_rules() -> None:
    F = np.array([[5.0, 5.0], [1.0, 1.0], [0.0, 0.0], [2.0, 9.0], [9.0, 2.0]])
    cv = np.array([0.0, 0.5, 0.2, 0.0, 0.0])
    D = pareto.domination_matrix(F, cv)
    assert D[0, 1] and D[0, 2]  # feasible beats infeasible, whatever the objectives
    assert D[2, 1] and not D[1, 2]  # of two infeasible, the smaller violation wins
    assert not D[0, 3] and not D[3, 4]  # feasible ones compare by Pareto domination only
    assert pareto.front_ranks(F, cv).tolist() == [0, 2, 1, 0, 0]


def test_nsga2_select_cuts_the_last_front_by_crowding() -> None:
    # front 0: three points; front 1: five points on a line, two of which are its ends
    F = np.array([[0, 2], [1, 1], [2, 0], [1, 5], [2, 4], [2.2, 3.8], [4, 2], [5, 1]], dtype=float)
    chosen = pareto.nsga2_select(F, None, 6)
    # all of front 0, then front 1's two ends (inf), then its most isolated interior point
    d = pareto.crowding_distance(F[3:])
    interior_best = 3 + int(np.argmax(np.where(np.isinf(d), -1, d)))
    assert set(chosen[:3].tolist()) == {0, 1, 2}
    assert set(chosen[3:].tolist()) == {3, 7, interior_best}


def test_hypervolume_hand_worked() -> None:
    F = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]])
    # staircase under reference (4, 4): 3 + 2 + 1 = 6 unit squares
    assert pareto.hypervolume(F, [4.0, 4.0]) == pytest.approx(6.0)
    assert pareto.hypervolume(np.array([[5.0, 0.0]]), [4.0, 4.0]) == 0.0  # outside
    assert pareto.hypervolume(np.array([[1.0, 1.0, 1.0]]), [2.0, 3.0, 4.0]) == pytest.approx(6.0)


def test_knee_of_a_hand_worked_front() -> None:
    # ends (0, 10) and (10, 0); the knee (2, 2) bulges towards the ideal
    F = np.array([[0.0, 10.0], [2.0, 2.0], [6.0, 3.0], [10.0, 0.0], [1.0, 7.0]])
    assert pareto.knee_index(F) == 1
    # on a straight front, every point is on the line: the first by index is the knee
    line = np.array([[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]])
    assert pareto.knee_index(line) in (0, 1, 2)


# -- against the brute-force references, many seeded random sets --------------------------------


@pytest.mark.parametrize("M", [2, 3])
def test_sorting_and_crowding_match_brute_force(M: int) -> None:
    rng = np.random.default_rng(13)
    for trial in range(60):
        n = int(rng.integers(1, 40))
        # small integer values make ties and duplicates common
        F = rng.integers(0, 6, size=(n, M)).astype(float)
        cv = np.where(rng.random(n) < 0.3, rng.integers(1, 4, size=n) / 4.0, 0.0)
        use_cv = trial % 2 == 1
        ranks = pareto.front_ranks(F, cv if use_cv else None)
        expected = _reference_ranks(F, cv if use_cv else None)
        assert ranks.tolist() == expected, (trial, F, cv)
        got = pareto.crowding_distance(F, ranks)
        want = _reference_crowding(F, expected)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


@pytest.mark.parametrize("M", [2, 3])
def test_hypervolume_matches_cell_counting(M: int) -> None:
    rng = np.random.default_rng(7)
    for _ in range(40):
        n = int(rng.integers(1, 12))
        ref = rng.integers(3, 8, size=M).astype(float)
        F = rng.integers(0, 9, size=(n, M)).astype(float)
        assert pareto.hypervolume(F, ref) == _cell_count_hypervolume(F, ref)


def test_hypervolume_is_unchanged_by_dominated_points_and_order() -> None:
    rng = np.random.default_rng(3)
    F = rng.random((30, 3))
    ref = np.ones(3) * 1.2
    base = pareto.hypervolume(F, ref)
    assert pareto.hypervolume(F[::-1], ref) == pytest.approx(base, rel=1e-12)
    assert pareto.hypervolume(np.vstack([F, F + 0.01]), ref) == pytest.approx(base, rel=1e-12)
