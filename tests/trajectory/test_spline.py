"""The knot spline against an independent construction, over many seeded random problems."""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.trajectory.extremes import trajectory_extremes
from jerkplan.trajectory.objectives import objective_values
from jerkplan.trajectory.spline import BoundaryState, KnotSpline, derivative_basis
from tests.support.spline_reference import reference_coefficients, reference_evaluate

N_PROBLEMS = 1000


def random_problem(rng: np.random.Generator) -> tuple[KnotSpline, np.ndarray]:
    """1-7 joints, 1-6 knots, unequal durations in [0.3, 3] s, random states and knots."""
    n = int(rng.integers(1, 8))
    m = int(rng.integers(1, 7))
    start = BoundaryState(rng.uniform(-3, 3, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n))
    goal = BoundaryState(rng.uniform(-3, 3, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n))
    durations = rng.uniform(0.3, 3.0, m + 1)
    spline = KnotSpline(start, goal, durations, samples_per_segment=int(rng.integers(2, 12)))
    x = np.concatenate([rng.uniform(-3, 3, m * n), rng.uniform(-2, 2, m * n)])
    return spline, x


def problems() -> list[tuple[KnotSpline, np.ndarray]]:
    rng = np.random.default_rng(20061204)
    return [random_problem(rng) for _ in range(N_PROBLEMS)]


PROBLEMS = problems()


def _scale(values: np.ndarray) -> float:
    return 1.0 + float(np.abs(values).max())


@pytest.mark.slow
def test_boundary_conditions_and_knot_continuity_to_1e_9() -> None:
    # Tolerance 1e-9 relative to the largest value involved: the closed forms lose a few
    # digits to cancellation for short segments (T^-3 in jerk), nothing more.
    for spline, x in PROBLEMS:
        samples = spline.samples(x[None, :])[0]  # (4, S, Ns, n)
        m, n = spline.n_knots, spline.n_joints
        knots = x.reshape(2, m, n)
        for order, (s, g) in enumerate(
            [
                (spline.start.q, spline.goal.q),
                (spline.start.v, spline.goal.v),
                (spline.start.a, spline.goal.a),
            ]
        ):
            scale = _scale(samples[order])
            np.testing.assert_allclose(samples[order, 0, 0], s, rtol=0, atol=1e-9 * scale)
            np.testing.assert_allclose(samples[order, -1, -1], g, rtol=0, atol=1e-9 * scale)
            # C0, C1, C2 at every inter-knot: end of segment i equals start of segment i+1.
            np.testing.assert_allclose(
                samples[order, :-1, -1], samples[order, 1:, 0], rtol=0, atol=1e-9 * scale
            )
        scale = _scale(samples[:2])
        np.testing.assert_allclose(samples[0, 1:, 0], knots[0], rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(samples[1, 1:, 0], knots[1], rtol=0, atol=1e-9 * scale)


@pytest.mark.slow
def test_samples_match_independent_linear_solve() -> None:
    for spline, x in PROBLEMS[:300]:
        m, n = spline.n_knots, spline.n_joints
        knots = x.reshape(2, m, n)
        reference = reference_coefficients(
            spline.start.q,
            spline.start.v,
            spline.start.a,
            spline.goal.q,
            spline.goal.v,
            spline.goal.a,
            knots[0],
            knots[1],
            spline.durations,
        )
        samples = spline.samples(x[None, :])[0]
        times = spline.sample_times.ravel()
        segments = np.repeat(np.arange(spline.n_segments), spline.samples_per_segment)
        for order in range(4):
            expected = reference_evaluate(reference, spline.durations, times, segments, order)
            got = samples[order].reshape(-1, n)
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * _scale(expected))


@pytest.mark.slow
def test_batch_equals_one_at_a_time() -> None:
    rng = np.random.default_rng(7)
    for spline, _ in PROBLEMS[:100]:
        X = rng.uniform(-2, 2, (9, spline.dimension))
        batch = spline.samples(X)
        objectives = objective_values(spline, X, "segment-peak-sum")
        # BLAS may sum a matrix product in another order for another batch size, so the two
        # agree to a few ulps, not bit for bit: 1e-12 relative to the largest sample.
        for p in range(X.shape[0]):
            alone = spline.samples(X[p : p + 1])[0]
            np.testing.assert_allclose(batch[p], alone, rtol=0, atol=1e-12 * _scale(alone))
            assert objectives[p] == pytest.approx(
                objective_values(spline, X[p], "segment-peak-sum")[0], rel=1e-12
            )


def _dense(spline: KnotSpline, x: np.ndarray, order: int, per_segment: int) -> np.ndarray:
    """Derivative ``order`` on a dense grid of every segment, shape (S, Ns, n), evaluated
    from the polynomial coefficients (a dense `sample_map` would be huge)."""
    t = np.linspace(0.0, 1.0, per_segment)
    coefficients = spline.coefficients(x[None, :])[0]  # (S, n, 6)
    values = np.einsum("tk,sjk->stj", derivative_basis(t, order), coefficients)
    return values / spline.durations[:, None, None] ** order


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["segment-peak-sum", "peak", "squared-integral"])
def test_exact_objective_matches_dense_sampling(kind: str) -> None:
    per_segment = 4001
    for spline, x in PROBLEMS[:200]:
        exact = objective_values(spline, x, kind)[0]
        jerk = _dense(spline, x, 3, per_segment)
        if kind == "squared-integral":
            # Simpson's rule is exact for polynomials of degree <= 3; jerk^2 has degree 4,
            # so the error is O(h^4): far below 1e-9 relative at 4001 points.
            h = 1.0 / (per_segment - 1)
            weights = np.ones(per_segment)
            weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
            unit = (jerk**2 * weights[None, :, None]).sum(axis=(1, 2)) * h / 3.0
            dense = float((unit * spline.durations).sum())
            assert dense == pytest.approx(exact, rel=1e-9)
            continue
        peaks = np.abs(jerk).max(axis=(1, 2)) if kind == "segment-peak-sum" else None
        dense = float(peaks.sum()) if peaks is not None else float(np.abs(jerk).max())
        # A sampled maximum is never above the true one, and misses it by at most
        # max|jerk''| h^2 / 8 per segment (Taylor at the vertex): bounded by 1e-6 relative here.
        assert dense <= exact * (1 + 1e-12)
        assert dense == pytest.approx(exact, rel=1e-6)


@pytest.mark.slow
def test_exact_extremes_bound_every_dense_sample() -> None:
    for spline, x in PROBLEMS[:300]:
        extremes = trajectory_extremes(spline, x)
        samples = np.stack([_dense(spline, x, order, 801) for order in range(3)])
        scale = 1e-9 * (1.0 + np.abs(samples).max())
        assert (samples.min(axis=2) >= extremes.minimum - scale).all()
        assert (samples.max(axis=2) <= extremes.maximum + scale).all()
        # ... and are attained: dense samples come within the grid's resolution.
        np.testing.assert_allclose(
            samples.max(axis=2), extremes.maximum, atol=1e-3 * _scale(samples)
        )


def test_paper_knots_reproduce_the_published_objective() -> None:
    # docs/method.md section 3: the paper's own knots give about 29.8 rad/s^3 under eq. 25.
    pi = np.pi
    spline = KnotSpline(
        BoundaryState(np.array([pi / 18, pi / 25]), np.zeros(2), np.zeros(2)),
        BoundaryState(np.array([4 * pi / 3, 6 * pi / 5]), np.zeros(2), np.zeros(2)),
        np.array([2.0, 2.0, 2.0]),
        50,
    )
    x = np.array([-0.8779, 0.0302, 0.2613, 1.8693, -1.2203, 0.0557, 3.8885, 2.0571])
    assert objective_values(spline, x, "segment-peak-sum")[0] == pytest.approx(29.8, abs=0.05)
