"""The limit contract: every measure of a limit agrees with an independent computation.

References used here, none of which goes through `jerkplan.limits`:
- margins and violations written out from the raw samples of `KnotSpline.evaluate` and the
  batched dynamics, with the normalisation stated in the docs (half the interval for a
  two-sided joint limit, the bound for a norm);
- LP rows against the sampled excess (two routes through the spline: its affine map and its
  sampled values);
- the linearisation against the affine rows (a finite difference of an affine function is
  exact up to round-off) and against per-direction differences of the dynamic constraints.
"""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.limits import FEASIBILITY_TOLERANCE, LIMIT_KINDS, Grid, LimitSet, Peaks
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.batch import free_floating_dynamics
from jerkplan.trajectory.baseline import baseline_knots
from tests.support.problem_files import paper_problem

ASYMMETRIC = (
    '  q: {lower: ["-pi/2", -1.0], upper: ["3*pi/2", 4.5]}\n'
    "  v: {lower: [-0.8, -1.1], upper: [1.3, 1.0]}\n"
    "  a: [1.0, 0.7]\n"
    "  tau: {lower: [-2.5, -1.5], upper: [3.0, 2.0]}\n"
    "  base_force: 4.0\n"
    "  base_moment: 2.5\n"
)
"""Different bounds per joint and side, so that a swapped side or joint shows."""


@pytest.fixture(scope="module")
def problem(tmp_path_factory: pytest.TempPathFactory) -> Problem:
    return paper_problem(tmp_path_factory.mktemp("limits"), ASYMMETRIC, "asymmetric.yaml")


def _random_knots(problem: Problem, count: int, seed: int) -> FloatArray:
    """Knots around the baseline, many of them breaking some limit."""
    rng = np.random.default_rng(seed)
    base = baseline_knots(problem.spline)
    return np.asarray(base + 0.6 * rng.normal(size=(count, base.size)))


def _reference(problem: Problem, X: FloatArray) -> dict[str, tuple[FloatArray, FloatArray]]:
    """(margin, violation) per kind, written out from the raw samples, shapes (P,) each."""
    spline = problem.spline
    times = spline.sample_times  # (S, Ns)
    limits = problem.limits
    out: dict[str, tuple[FloatArray, FloatArray]] = {}
    kinematic: list[FloatArray] = []
    for order in range(3):
        # evaluate assigns a knot time to the later segment; use each segment's own samples
        per_x = []
        for x in X:
            rows = [
                spline.evaluate(x, np.clip(times[i], None, times[i, -1] - 1e-13), order)
                for i in range(spline.n_segments)
            ]
            per_x.append(np.concatenate(rows))
        kinematic.append(np.stack(per_x))  # (P, S*Ns, n)
    q, qd, qdd = (k.reshape(X.shape[0], spline.n_segments, -1, spline.n_joints) for k in kinematic)
    dyn = free_floating_dynamics(problem.robot, q, qd, qdd)
    tau = dyn.tau.reshape(X.shape[0], -1, spline.n_joints)
    for kind, values in zip(("q", "v", "a", "tau"), (*kinematic, tau), strict=True):
        bounds = getattr(limits, kind)
        margin = np.minimum(bounds.upper - values, values - bounds.lower).min(axis=(1, 2))
        half = (bounds.upper - bounds.lower) / 2.0
        excess = np.maximum(values - bounds.upper, bounds.lower - values) / half
        out[kind] = (margin, np.maximum(excess.max(axis=(1, 2)), 0.0))
    for kind, vectors in (("base_force", dyn.base_force), ("base_moment", dyn.base_moment)):
        bound = getattr(limits, kind)
        worst = np.linalg.norm(vectors, axis=-1).reshape(X.shape[0], -1).max(axis=1)
        out[kind] = (bound - worst, np.maximum(worst - bound, 0.0) / bound)
    return out


def test_margins_and_violations_match_a_hand_written_reference(problem: Problem) -> None:
    X = _random_knots(problem, 12, seed=3)
    limit_set = LimitSet(problem, Grid())
    motion = limit_set.motion(X)
    margins, violations = limit_set.margins(motion), limit_set.violations(motion)
    reference = _reference(problem, X)
    # the reference samples 1e-13 s before each segment's end: |dv| <= |jerk| 1e-13 ~ 1e-12
    for kind, (margin, violation) in reference.items():
        k = LIMIT_KINDS.index(kind)
        np.testing.assert_allclose(margins[:, k], margin, rtol=0, atol=1e-9, err_msg=kind)
        np.testing.assert_allclose(violations[:, k], violation, rtol=0, atol=1e-9, err_msg=kind)
    assert (violations.max(axis=1) > FEASIBILITY_TOLERANCE).any()  # the cases do break limits
    unset = LIMIT_KINDS.index("base_attitude")
    assert np.all(np.isinf(margins[:, unset])) and np.all(violations[:, unset] == 0.0)


def test_lp_rows_give_the_sampled_excess_of_every_affine_limit(problem: Problem) -> None:
    X = _random_knots(problem, 8, seed=4)
    limit_set = LimitSet(problem, Peaks())
    motion = limit_set.motion(X)
    assert [limit.kind for limit in limit_set.affine] == ["q", "v", "a"]
    for limit in limit_set.affine:
        A, b = limit.affine_rows(problem.spline)
        np.testing.assert_allclose(X @ A.T - b, limit.grid_excess(motion), rtol=0, atol=1e-10)


def test_the_normalised_constraint_is_met_exactly_when_the_margin_is_not_negative(
    problem: Problem,
) -> None:
    X = _random_knots(problem, 20, seed=5)
    limit_set = LimitSet(problem, Peaks())
    motion = limit_set.motion(X)
    for limit in limit_set.active:
        g = limit.normalised(motion).max(axis=1)
        margin = limit.margin(motion)
        assert np.array_equal(g <= 0.0, margin >= 0.0), limit.kind


def test_linearisation_matches_the_affine_rows_and_one_sided_differences(
    problem: Problem,
) -> None:
    x = _random_knots(problem, 1, seed=6)[0]
    limit_set = LimitSet(problem, Grid())
    step = 1e-5
    # affine limits: a central difference of an affine function is exact up to round-off
    for limit in limit_set.affine:
        A, _ = limit.affine_rows(problem.spline)
        scale = limit.normalised(limit_set.motion(x[None, :])) / limit.excess(
            limit_set.motion(x[None, :])
        )
        lin = limit_set.linearise(x, step, (limit,))
        np.testing.assert_allclose(lin.jacobian, A * scale[0][:, None], rtol=1e-6, atol=1e-8)
    # dynamic limits: against forward differences, one direction at a time (O(h) agreement)
    lin = limit_set.linearise(x, step)
    for d in range(x.size):
        e = np.zeros_like(x)
        e[d] = 1e-6
        forward = limit_set.constraints(limit_set.motion(np.stack([x, x + e])))
        np.testing.assert_allclose(
            (forward[1] - forward[0]) / 1e-6, lin.jacobian[:, d], rtol=0, atol=1e-4
        )
    # the values are those of x itself (batch size changes BLAS round-off only: 1e-12)
    np.testing.assert_allclose(
        lin.values, limit_set.constraints(limit_set.motion(x[None, :]))[0], rtol=0, atol=1e-12
    )
