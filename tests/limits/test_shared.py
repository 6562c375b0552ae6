"""Judgements shared by the `LimitSet`s of one problem through a caller's `JudgementCache`.

The reference is the same judgement computed with nothing shared (no cache): a shared motion
must be the one a fresh set computes, to the last bit, and a set that reads one must go on
(its warm start for the next point) exactly as if it had computed it. A cache serves one
problem object: a set of another one, an equal copy included, refuses it.
"""

from __future__ import annotations

import itertools
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from jerkplan.limits import Certify, Grid, JudgementCache, LimitSet, Peaks, Report, Rule
from jerkplan.limits.cache import JUDGEMENTS_KEPT, LimitSetData
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.baseline import baseline_knots
from tests.support.problem_files import paper_problem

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


def _judged(limit_set: LimitSet, X: FloatArray, data: LimitSetData | None = None) -> bytes:
    """Every verdict and located peak of the motion of ``X``, as bytes."""
    motion = limit_set.motion(X, data)
    assert motion.peaks is not None
    parts = [limit_set.violations(motion), limit_set.margins(motion)]
    for found in motion.peaks.values():
        parts += [found.excess, found.time, found.bound]
    return b"".join(np.ascontiguousarray(part).tobytes() for part in parts)


RULES: dict[str, Rule] = {"every": Peaks(), "worst": Report(), "near": Certify()}


@pytest.mark.parametrize("name", list(RULES))
@pytest.mark.parametrize("seed", range(4))
def test_a_shared_judgement_is_the_one_a_fresh_set_computes(
    planar: Problem, seed: int, name: str
) -> None:
    X = _points(planar, seed)
    rule = RULES[name]
    alone = LimitSet(planar, rule)
    data = alone.create_data()
    first, second = _judged(alone, X[:1], data), _judged(alone, X[1:], data)  # second warm
    cache = JudgementCache(planar)
    LimitSet(planar, rule).motion(X[:1], LimitSet(planar, rule).create_data(cache))  # fills it
    reader = LimitSet(planar, rule)
    mine = reader.create_data(cache)
    shared = reader.motion(X[:1], mine)
    assert shared is LimitSet(planar, rule).motion(X[:1], reader.create_data(cache))
    assert _judged(reader, X[:1], mine) == first
    # the reader starts the next point from the shared peaks, as a set that searched them
    assert _judged(reader, X[1:], mine) == second


@pytest.mark.parametrize("seed", range(3))
def test_a_judgement_on_samples_another_rule_made_is_the_one_a_fresh_set_computes(
    planar: Problem, seed: int
) -> None:
    # the certificate (Certify) and the report (Report) of one answer: the second reads the
    # first's grid motion, and its own rule's attitude error estimate is added to it or not
    X = _points(planar, seed)[:1]
    fresh = {name: _judged(LimitSet(planar, rule), X) for name, rule in RULES.items()}
    assert fresh["near"] != fresh["worst"]  # the attitude error estimate, at least
    for first, second in itertools.permutations(RULES, 2):
        cache = JudgementCache(planar)
        writer = LimitSet(planar, RULES[first])
        writer.motion(X, writer.create_data(cache))
        reader = LimitSet(planar, RULES[second])
        assert _judged(reader, X, reader.create_data(cache)) == fresh[second], (first, second)
        assert len(cache) == 3  # the two judgements and ONE grid motion, sampled once


@pytest.mark.parametrize("sampler_first", [True, False])
def test_a_set_with_a_sampler_of_its_own_reads_only_what_that_sampler_made(
    tmp_path: Path, sampler_first: bool
) -> None:
    # a kinematic problem: its sets sample no dynamics, but a set asked for them (a fitness
    # of effort) samples them; neither may read the other's judgement or grid motion
    kinematic = paper_problem(tmp_path, "  tau: none\n  v: 3.0\n  a: 3.0\n")
    x = _points(kinematic, 3)[:1]
    plain, sampling = LimitSet(kinematic, Peaks()), LimitSet(kinematic, Peaks(), dynamics=True)
    fresh = sampling.motion(x)
    assert fresh.tau is not None
    cache = JudgementCache(kinematic)
    if sampler_first:
        sampling.motion(x, sampling.create_data(cache))
        assert plain.motion(x, plain.create_data(cache)).tau is None
    else:
        plain.motion(x, plain.create_data(cache))
        motion = sampling.motion(x, sampling.create_data(cache))
        assert motion.tau is not None
        np.testing.assert_array_equal(motion.tau, fresh.tau)


def test_adopt_adds_the_attitude_error_estimate_it_computes_or_is_given(
    planar: Problem,
) -> None:
    X = _points(planar, 5)
    polish_rule = LimitSet(planar, Certify()).sampler  # adds the estimate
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
    assert LimitSet(planar, Peaks()).sampler.adopt(raw).base_attitude_error is None
    with pytest.raises(AssertionError):
        polish_rule.adopt(own)


def test_a_set_with_a_warm_start_does_not_read_the_cache_and_another_problem_refuses_it(
    planar: Problem,
) -> None:
    X = _points(planar, 7)
    cache = JudgementCache(planar)
    shared = LimitSet(planar, Peaks()).motion(X[1:], LimitSet(planar, Peaks()).create_data(cache))
    warm = LimitSet(planar, Peaks())
    data = warm.create_data(cache)
    warm.motion(X[:1], data)
    assert warm.motion(X[1:], data) is not shared  # its own search, from X[0]'s peaks
    for rule in (Grid(), Certify()):  # another rule: its own judgement
        other_rule = LimitSet(planar, rule)
        assert other_rule.motion(X[1:], other_rule.create_data(cache)) is not shared
    other = replace(planar, objective=planar.objective)  # an equal problem, another object
    with pytest.raises(ValueError, match="its own problem"):
        LimitSet(other, Peaks()).create_data(cache)
    # without a cache nothing is shared: every fresh judgement is computed anew
    alone = LimitSet(planar, Peaks())
    assert alone.motion(X[1:]) is not alone.motion(X[1:])


def test_a_cache_keeps_the_last_few_cold_judgements(planar: Problem) -> None:
    cache = JudgementCache(planar)
    X = np.concatenate([_points(planar, seed) for seed in range(JUDGEMENTS_KEPT + 1)])

    def judged(row: int) -> object:
        limit_set = LimitSet(planar, Peaks())
        return limit_set.motion(X[row : row + 1], limit_set.create_data(cache))

    first = judged(0)
    for row in range(1, JUDGEMENTS_KEPT + 1):
        judged(row)
    assert len(cache) == 2 * JUDGEMENTS_KEPT  # each judgement and its samples
    last = len(X) - 1
    assert judged(last) is judged(last)
    assert judged(0) is not first  # the oldest was dropped
