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
from pathlib import Path

import numpy as np
import pytest

from jerkplan.limits import LimitSet
from jerkplan.limits.peaks import PeakSearch
from jerkplan.planning.objectives import ObjectivesFitness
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


@pytest.mark.parametrize("fitness_first", [True, False])
def test_a_set_with_a_sampler_of_its_own_reads_only_what_that_sampler_made(
    tmp_path: Path, fitness_first: bool
) -> None:
    # a kinematic problem: its sets sample no dynamics, but a fitness of effort swaps in a
    # sampler that does; neither may read the other's judgement or grid motion
    kinematic = paper_problem(tmp_path, "  tau: none\n  v: 3.0\n  a: 3.0\n")
    x = _points(kinematic, 3)[:1]
    effort = ("segment-peak-sum", "effort")
    fresh = ObjectivesFitness(kinematic, effort, resolution="exact")(x).objectives
    kinematic.judgements.clear()
    if fitness_first:
        ObjectivesFitness(kinematic, effort, resolution="exact")(x)
        assert LimitSet(kinematic).motion(x).tau is None
    else:
        LimitSet(kinematic).motion(x)
        np.testing.assert_array_equal(
            ObjectivesFitness(kinematic, effort, resolution="exact")(x).objectives, fresh
        )


def test_adopt_adds_the_attitude_error_estimate_it_computes_or_is_given(
    planar: Problem,
) -> None:
    X = _points(planar, 5)
    polish_rule = LimitSet(planar, search="near").sampler  # adds the estimate
    raw = polish_rule.raw(X)
    assert raw.base_attitude is not None and raw.base_attitude_error is None
    own = polish_rule.adopt(raw)
    error = own.base_attitude_error
    assert error is not None and own.base_attitude is not None
    np.testing.assert_array_equal(own.base_attitude, raw.base_attitude + error)
    # Richardson's estimate as a running maximum along the motion: >= 0, never decreasing
    flat = error.reshape(error.shape[0], -1)
    assert (flat >= 0.0).all() and (np.diff(flat, axis=1) >= 0.0).all() and flat[:, -1].max() > 0
    # each row its own, or the first row's for all, or the one given for all
    alone = polish_rule.adopt(polish_rule.raw(X[1:])).base_attitude_error
    assert alone is not None
    # the same estimate, to the round-off of rotations of order 1 rad (a batch of two does
    # not give a row the bits it gets alone; the estimate is a difference of rotations)
    np.testing.assert_allclose(error[1], alone[0], rtol=0.0, atol=1e-15)
    first = polish_rule.adopt(raw, first_error=True).base_attitude_error
    assert first is not None
    np.testing.assert_array_equal(first, np.broadcast_to(error[:1], error.shape))
    given = np.random.default_rng(0).uniform(0.0, 1e-9, error.shape[1:])
    told = polish_rule.adopt(raw, error=given).base_attitude_error
    assert told is not None
    np.testing.assert_array_equal(told, np.broadcast_to(given, error.shape))
    # the report's rule adds none, and a motion that has one is not adopted twice
    assert LimitSet(planar).sampler.adopt(raw).base_attitude_error is None
    with pytest.raises(AssertionError):
        polish_rule.adopt(own)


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
