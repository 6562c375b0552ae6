"""Judgements shared by the `LimitSet`s of one problem (`Problem.judgements`).

The reference is the same judgement computed with nothing shared (the problem's judgements
emptied before every call): a shared motion must be the one a fresh set computes, to the last
bit, and a set that reads one must go on (its warm start for the next point) exactly as if it
had computed it. The share belongs to one problem object: another one, a copy made by
`dataclasses.replace` or by pickling included, starts empty.
"""

from __future__ import annotations

import itertools
import pickle
from dataclasses import replace

import numpy as np
import pytest

from jerkplan.limits import LimitSet
from jerkplan.limits.peaks import PeakSearch
from jerkplan.problem.model import JUDGEMENTS_KEPT, FloatArray, Problem
from jerkplan.trajectory.baseline import baseline_knots
from tests.problem_files import paper_problem

# limits near the baseline's own peaks, so that many intervals are searched
LIMITS = (
    "  v: 3.0\n  a: 3.0\n  tau: 1.2\n  base_force: 2.0\n  base_moment: 0.8\n  base_attitude: 1.2\n"
)


@pytest.fixture(scope="module")
def planar(tmp_path_factory: pytest.TempPathFactory) -> Problem:
    return paper_problem(tmp_path_factory.mktemp("shared"), LIMITS, "planar.yaml")


def _points(problem: Problem, seed: int) -> FloatArray:
    """Two nearby knot vectors around the baseline, shape (2, D)."""
    rng = np.random.default_rng(seed)
    x = baseline_knots(problem.spline) + 0.05 * rng.standard_normal(problem.spline.dimension)
    return np.stack([x, x + 1e-4 * rng.standard_normal(x.size)])


def _judged(limit_set: LimitSet, X: FloatArray) -> bytes:
    """Every verdict and located peak of the motion of ``X``, as bytes."""
    motion = limit_set.motion(X)
    assert motion.peaks is not None
    parts = [limit_set.violations(motion), limit_set.margins(motion)]
    for found in motion.peaks.values():
        parts += [found.excess, found.time, found.bound]
    return b"".join(np.ascontiguousarray(part).tobytes() for part in parts)


@pytest.mark.parametrize("search", ["every", "worst", "near"])
@pytest.mark.parametrize("seed", range(4))
def test_a_shared_judgement_is_the_one_a_fresh_set_computes(
    planar: Problem, seed: int, search: PeakSearch
) -> None:
    X = _points(planar, seed)
    planar.judgements.clear()
    alone = LimitSet(planar, search=search)
    first, second = _judged(alone, X[:1]), _judged(alone, X[1:])  # the second one warm
    planar.judgements.clear()
    LimitSet(planar, search=search).motion(X[:1])  # fills the share
    reader = LimitSet(planar, search=search)
    shared = reader.motion(X[:1])
    assert shared is LimitSet(planar, search=search).motion(X[:1])
    assert _judged(reader, X[:1]) == first
    # the reader starts the next point from the shared peaks, as a set that searched them
    assert _judged(reader, X[1:]) == second


@pytest.mark.parametrize("seed", range(3))
def test_a_judgement_on_samples_another_rule_made_is_the_one_a_fresh_set_computes(
    planar: Problem, seed: int
) -> None:
    # the certificate (near) and the report (worst) of one answer: the second reads the
    # first's grid motion, and its own rule's attitude error estimate is added to it or not
    X = _points(planar, seed)[:1]
    fresh = {}
    searches: tuple[PeakSearch, ...] = ("near", "worst", "every")
    for search in searches:
        planar.judgements.clear()
        fresh[search] = _judged(LimitSet(planar, search=search), X)
    assert fresh["near"] != fresh["worst"]  # the attitude error estimate, at least
    for first, second in itertools.permutations(searches, 2):
        planar.judgements.clear()
        LimitSet(planar, search=first).motion(X)
        assert _judged(LimitSet(planar, search=second), X) == fresh[second], (first, second)


def test_a_set_with_a_warm_start_or_another_problem_does_not_read_the_share(
    planar: Problem,
) -> None:
    X = _points(planar, 7)
    planar.judgements.clear()
    shared = LimitSet(planar).motion(X[1:])
    warm = LimitSet(planar)
    warm.motion(X[:1])
    assert warm.motion(X[1:]) is not shared  # its own search, from X[0]'s peaks
    other = replace(planar, objective=planar.objective)  # an equal problem, another object
    assert LimitSet(other).motion(X[1:]) is not shared
    assert LimitSet(planar, resolution="grid").motion(X[1:]) is not shared
    assert LimitSet(planar, search="near").motion(X[1:]) is not shared
    # the judgements a problem made are its own: a copy of it starts with none
    assert len(planar.judgements) > 0
    assert len(other.judgements) == 2  # its own judgement and grid motion, just made
    assert len(pickle.loads(pickle.dumps(planar)).judgements) == 0


def test_a_problem_keeps_the_last_few_cold_judgements(planar: Problem) -> None:
    planar.judgements.clear()
    X = np.concatenate([_points(planar, seed) for seed in range(JUDGEMENTS_KEPT + 1)])
    first = LimitSet(planar).motion(X[:1])
    for row in range(1, JUDGEMENTS_KEPT + 1):
        LimitSet(planar).motion(X[row : row + 1])
    assert len(planar.judgements) == 2 * JUDGEMENTS_KEPT  # each judgement and its samples
    assert LimitSet(planar).motion(X[-1:]) is LimitSet(planar).motion(X[-1:])
    assert LimitSet(planar).motion(X[:1]) is not first  # the oldest was dropped
