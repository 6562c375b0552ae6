"""Kinematic limits in continuous time: exact extremes, limit margins, LP cuts, the jerk limit.

Independent references: the spline rebuilt by solving each segment's interpolation conditions
(`tests.support.spline_reference`, real time) and its extremes by `numpy.polynomial` root finding
(companion matrices of numpy's own, not jerkplan's), and dense evaluation.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from numpy.polynomial import polynomial as npoly

from jerkplan.bound.lp import kinematic_bound
from jerkplan.limits import FEASIBILITY_TOLERANCE, LIMIT_KINDS, Certify, Grid, LimitSet, Peaks
from jerkplan.problem.model import FloatArray, JointBounds, Problem
from jerkplan.trajectory.extremes import sampled_bounds, segment_extremes
from jerkplan.trajectory.spline import BoundaryState, KnotSpline
from tests.support.problem_files import paper_problem
from tests.support.spline_reference import reference_coefficients


def _random_spline(rng: np.random.Generator) -> tuple[KnotSpline, FloatArray]:
    """1-6 joints, 1-4 knots, unequal durations, random states; 4 knot sets per spline."""
    n = int(rng.integers(1, 7))
    m = int(rng.integers(1, 5))
    start = BoundaryState(rng.uniform(-3, 3, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n))
    goal = BoundaryState(rng.uniform(-3, 3, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n))
    spline = KnotSpline(start, goal, rng.uniform(0.3, 3.0, m + 1), int(rng.integers(2, 30)))
    X = np.concatenate([rng.uniform(-3, 3, (4, m * n)), rng.uniform(-2, 2, (4, m * n))], axis=1)
    return spline, X


def _reference_extremes(spline: KnotSpline, x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Min and max of orders 0..3 per segment and joint, (4, S, n) each, by numpy roots."""
    m, n = spline.n_knots, spline.n_joints
    knots = x.reshape(2, m, n)
    s, g = spline.start, spline.goal
    segments = reference_coefficients(
        s.q, s.v, s.a, g.q, g.v, g.a, knots[0], knots[1], spline.durations
    )
    low = np.empty((4, spline.n_segments, n))
    high = np.empty_like(low)
    for i, coefficients in enumerate(segments):
        T = spline.durations[i]
        for j in range(n):
            poly = coefficients[j]
            for order in range(4):
                slope = npoly.polyder(poly) if poly.size > 1 else np.zeros(1)
                # round-off in a leading coefficient wrecks numpy's companion matrix: trim it
                slope = npoly.polytrim(slope, 1e-12 * float(np.abs(slope).max(initial=1e-300)))
                roots = npoly.polyroots(slope) if slope.size > 1 else np.empty(0)
                real = roots[np.abs(roots.imag) < 1e-7].real
                times = np.concatenate([[0.0, T], real[(real > 0.0) & (real < T)]])
                values = npoly.polyval(times, poly)
                low[order, i, j], high[order, i, j] = values.min(), values.max()
                poly = npoly.polyder(poly)
    return low, high


@pytest.mark.slow
def test_exact_extremes_match_independent_root_finding_over_seeded_random_splines() -> None:
    rng = np.random.default_rng(1204)
    for _ in range(150):
        spline, X = _random_spline(rng)
        extremes = segment_extremes(spline, X)
        for p, x in enumerate(X):
            low, high = _reference_extremes(spline, x)
            # both routes lose ~1e-12 relative to cancellation in the T^-3 of jerk
            tolerance = 1e-9 * (1.0 + np.abs(np.stack([low, high])).max())
            np.testing.assert_allclose(extremes.maximum[p], high, rtol=0, atol=tolerance)
            np.testing.assert_allclose(extremes.minimum[p], low, rtol=0, atol=tolerance)


@pytest.mark.slow
def test_sampled_bounds_enclose_the_independent_extremes_over_seeded_random_splines() -> None:
    # the polish's cheap test (no roots): below every minimum, above every maximum; and
    # close, at grids that resolve the polynomial (the slack is M2 Delta^2 / 8)
    rng = np.random.default_rng(1205)
    for _ in range(60):
        spline, X = _random_spline(rng)
        samples = spline.samples(X)
        bounds = [sampled_bounds(spline, X, samples, order) for order in range(4)]
        for p, x in enumerate(X):
            ref_low, ref_high = _reference_extremes(spline, x)
            tolerance = 1e-9 * (1.0 + np.abs(np.stack([ref_low, ref_high])).max())
            for order, (low, high) in enumerate(bounds):
                assert (high[p] >= ref_high[order] - tolerance).all()
                assert (low[p] <= ref_low[order] + tolerance).all()


def test_a_near_only_judgement_gives_the_exact_verdict(kinematic_problem: Problem) -> None:
    # the Certify rule reads a limit from the sampled bounds when no segment can
    # reach it: the verdict (feasible, and the violation of each kind) is the exact one
    # around the LP optimum, where v binds (its exact extremes are needed) and q and a do not
    bound = kinematic_bound(kinematic_problem)
    assert bound.x is not None
    rng = np.random.default_rng(31)
    X = bound.x + rng.normal(size=(60, bound.x.size)) * rng.uniform(0.0, 0.02, (60, 1))
    exact, near = LimitSet(kinematic_problem, Peaks()), LimitSet(kinematic_problem, Certify())
    reference = exact.violations(exact.motion(X))
    judged = near.violations(near.motion(X))
    assert 5 < int(exact.feasible(exact.motion(X)).sum()) < 55  # both verdicts occur
    np.testing.assert_array_equal(near.feasible(near.motion(X)), exact.feasible(exact.motion(X)))
    np.testing.assert_allclose(judged, reference, rtol=0, atol=1e-15)


def test_the_argmax_is_where_the_maximum_is_attained() -> None:
    rng = np.random.default_rng(77)
    spline, X = _random_spline(rng)
    extremes = segment_extremes(spline, X)
    for p, x in enumerate(X):
        for order in range(4):
            for i in range(spline.n_segments):
                # evaluate assigns a knot time to the later segment: stay just inside
                t = np.clip(extremes.argmax[p, order, i], 1e-12, 1 - 1e-12)
                time = spline.knot_times[i] + spline.durations[i] * t
                joints = np.arange(spline.n_joints)
                value = spline.evaluate(x, time, order)[joints, joints]
                np.testing.assert_allclose(
                    value, extremes.maximum[p, order, i], rtol=1e-9, atol=1e-9
                )


KINEMATIC = '  q: {lower: "-2*pi", upper: "2*pi"}\n  v: 1.2\n  a: 1.0\n  tau: none\n'


@pytest.fixture(scope="module")
def kinematic_problem(tmp_path_factory: pytest.TempPathFactory) -> Problem:
    return paper_problem(tmp_path_factory.mktemp("continuous"), KINEMATIC, "kinematic.yaml")


def _dense_extremes(problem: Problem, x: FloatArray, order: int, points: int) -> FloatArray:
    """max |derivative order| per joint over `points` per segment, by `evaluate`, shape (n,)."""
    spline = problem.spline
    inside = np.linspace(1e-12, 1 - 1e-12, points)
    values = [
        spline.evaluate(x, spline.knot_times[i] + spline.durations[i] * inside, order)
        for i in range(spline.n_segments)
    ]
    return np.asarray(np.abs(np.concatenate(values)).max(axis=0))


def _with_limits(problem: Problem, **bounds: JointBounds) -> Problem:
    return replace(problem, limits=replace(problem.limits, **bounds))


@pytest.mark.slow
def test_a_limit_equal_to_the_sampled_maximum_is_broken_between_the_samples(
    kinematic_problem: Problem,
) -> None:
    # Knots whose sampled velocity maximum is exactly on the limit: the grid calls them
    # feasible (margin 0), the exact extremes find the true peak between two samples.
    rng = np.random.default_rng(5)
    spline = kinematic_problem.spline
    found = 0
    for _ in range(40):
        x = 0.3 * rng.normal(size=spline.dimension) + 1.0
        grid_peak = np.abs(spline.samples(x[None, :])[0, 1]).max(axis=(0, 1))  # (n,)
        problem = _with_limits(kinematic_problem, v=JointBounds(-grid_peak, grid_peak))
        grid, exact = LimitSet(problem, Grid()), LimitSet(problem, Peaks())
        k = LIMIT_KINDS.index("v")
        assert grid.margins(grid.motion(x[None, :]))[0, k] == pytest.approx(0.0, abs=1e-15)
        low, high = _reference_extremes(problem.spline, x)
        true_peak = np.maximum(high[1].max(axis=0), -low[1].min(axis=0))  # (n,)
        expected = float((true_peak - grid_peak).max())
        margin = float(exact.margins(exact.motion(x[None, :]))[0, k])
        assert -margin == pytest.approx(expected, abs=1e-12)
        # and dense samples (spacing 1e-4 s) come up to it from below
        dense = float((_dense_extremes(problem, x, 1, 20001) - grid_peak).max())
        assert expected - 1e-7 <= dense <= expected + 1e-12
        found += expected > 1e-6
    assert found > 20  # most random peaks fall between samples


def test_the_lp_bound_meets_the_kinematic_limits_at_every_instant(
    kinematic_problem: Problem,
) -> None:
    for objective in ("segment-peak-sum", "peak", "squared-integral"):
        problem = replace(kinematic_problem, objective=objective)
        bound = kinematic_bound(problem)
        assert bound.status == "optimal" and bound.x is not None
        low, high = _reference_extremes(problem.spline, bound.x)
        limits = problem.limits
        for order, bounds in ((1, limits.v), (2, limits.a)):
            # 1e-9 of the limit (FEASIBILITY_TOLERANCE with scale = the limit), plus round-off
            assert (high[order].max(axis=0) <= bounds.upper * (1 + 1e-9) + 1e-12).all()
            assert (low[order].min(axis=0) >= bounds.lower * (1 + 1e-9) - 1e-12).all()
        checker = LimitSet(problem, Peaks())
        assert checker.violations(checker.motion(bound.x[None, :])).max() <= FEASIBILITY_TOLERANCE


def test_a_jerk_limit_holds_at_every_instant_and_costs_what_it_must(
    kinematic_problem: Problem,
) -> None:
    problem = replace(kinematic_problem, objective="peak")
    free = kinematic_bound(problem)
    assert free.status == "optimal" and free.x is not None and free.value is not None
    # the free optimum's jerk per joint; limit joint 2 below its own peak
    peaks = _dense_extremes(problem, free.x, 3, 20001)
    limit = np.array([np.inf, 0.8 * peaks[1]])
    limited = _with_limits(problem, jerk=JointBounds(-limit, limit))
    bound = kinematic_bound(limited)
    assert bound.status == "optimal" and bound.x is not None and bound.value is not None
    low, high = _reference_extremes(limited.spline, bound.x)
    assert high[3, :, 1].max() <= limit[1] * (1 + 1e-9) + 1e-12
    assert low[3, :, 1].min() >= -limit[1] * (1 + 1e-9) - 1e-12
    # a tighter problem never has a lower optimum; each value is an LP relaxation's, which
    # stops within CUT_TOLERANCE (1e-10 relative) of its own exact optimum
    assert bound.value >= free.value * (1 - 2e-10)
    checker = LimitSet(limited, Peaks())
    k = LIMIT_KINDS.index("jerk")
    assert checker.violations(checker.motion(bound.x[None, :]))[0, k] <= FEASIBILITY_TOLERANCE
    # and the free optimum breaks it: the limit is exact, not on samples
    assert checker.violations(checker.motion(free.x[None, :]))[0, k] > 0.1


def test_a_jerk_limit_in_a_problem_file_is_read_per_joint(tmp_path: Path) -> None:
    problem = paper_problem(tmp_path, KINEMATIC + "  jerk: [2.0, 3.0]\n", "jerk.yaml")
    assert problem.limits.jerk is not None
    np.testing.assert_array_equal(problem.limits.jerk.upper, [2.0, 3.0])
    np.testing.assert_array_equal(problem.limits.jerk.lower, [-2.0, -3.0])
    assert [limit.kind for limit in LimitSet(problem, Peaks()).affine] == ["q", "v", "a", "jerk"]
