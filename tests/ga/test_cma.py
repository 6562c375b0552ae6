"""CMA-ES inside the engine (Hansen 2016): parameters, one update by hand, runs, Deb ranking."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.typing import NDArray

from jerkplan.ga import Evaluation, GASettings, registry, run_ga
from jerkplan.ga.operators.base import Context, Outcome
from jerkplan.ga.operators.cma import CMA, CMASettings, Parameters, Strategy, shorten
from jerkplan.ga.presets import PRESETS
from tests.support.ga_runs import real_run


def test_parameters_by_hand_for_lambda_4_in_2_dimensions() -> None:
    # w'_i = ln 2.5 - ln i = 0.91629, 0.22314, -0.18232, -0.47000; mu = 2
    p = Parameters.default(4, 2)
    pos = np.array([math.log(2.5), math.log(2.5 / 2)])
    assert p.mu == 2
    np.testing.assert_allclose(p.weights[:2], pos / pos.sum(), rtol=1e-15)
    mu_eff = 1.139434283188365**2 / (0.9162907318741551**2 + 0.22314355131420982**2)
    assert p.mu_eff == pytest.approx(mu_eff, rel=1e-14)  # 1.45979
    assert p.c_1 == pytest.approx(2 / (3.3**2 + mu_eff), rel=1e-14)  # 0.161946
    # c_mu = 2 (mu_eff - 2 + 1/mu_eff) / ((2 + 2)^2 + mu_eff) = 0.0165890 (< 1 - c_1)
    assert p.c_mu == pytest.approx(2 * (mu_eff - 2 + 1 / mu_eff) / (16 + mu_eff), rel=1e-14)
    assert p.c_mu == pytest.approx(0.01658897163132102, rel=1e-12)
    # negative weights: min(1 + c_1/c_mu = 10.76, 1 + 2 mu_eff^- / (mu_eff + 2) = 1.968,
    # (1 - c_1 - c_mu) / (2 c_mu) = 24.76) = 1.968 spread over |w'_3| + |w'_4| = 0.65233
    np.testing.assert_allclose(p.weights[2:], [-0.5500162853285433, -1.417877593820792], rtol=1e-12)
    assert p.weights[2:].sum() == pytest.approx(-1.9678938791493352, rel=1e-12)
    assert p.c_sigma == pytest.approx((mu_eff + 2) / (2 + mu_eff + 5), rel=1e-14)  # 0.40897
    # sqrt((mu_eff - 1) / 3) - 1 < 0, so d_sigma = 1 + c_sigma
    assert p.d_sigma == pytest.approx(1 + p.c_sigma, rel=1e-14)
    assert p.c_c == pytest.approx((4 + mu_eff / 2) / (2 + 4 + mu_eff), rel=1e-14)  # 0.63405
    assert p.chi_n == pytest.approx(math.sqrt(2) * (1 - 1 / 8 + 1 / 84), rel=1e-14)


@pytest.mark.slow
@pytest.mark.parametrize(("lam", "n"), [(7, 3), (10, 8), (13, 24), (50, 24), (100, 28)])
def test_parameters_agree_with_pycma_where_pycma_follows_the_tutorial(lam: int, n: int) -> None:
    # pycma (an independent implementation) uses Table 1's positive weights, mu_eff, c_1 and
    # c_c; its c_mu, c_sigma and damping carry later refinements, so they are not compared
    cma = pytest.importorskip("cma")
    es = cma.CMAEvolutionStrategy([0.0] * n, 0.3, {"popsize": lam, "verbose": -9})
    p = Parameters.default(lam, n)
    np.testing.assert_allclose(p.weights[: p.mu], np.asarray(es.sp.weights)[: p.mu], rtol=1e-12)
    assert p.mu_eff == pytest.approx(es.sp.weights.mueff, rel=1e-12)
    assert p.c_1 == pytest.approx(es.sp.c1, rel=1e-12)
    assert p.c_c == pytest.approx(es.sp.cc, rel=1e-12)
    assert p.weights[lam // 2 + lam % 2 :].max() < 0.0  # the worst lambda - mu get w < 0


def test_one_update_by_hand_in_2_dimensions() -> None:
    p = Parameters.default(4, 2)
    s = Strategy(np.array([0.5, 0.5]), 0.2, p)
    y = np.array([[1.0, 0.0], [0.0, 2.0], [1.0, 1.0], [-2.0, 0.0]])  # best first
    s.update(y)
    w = p.weights
    y_w = np.array([w[0], 2 * w[1]])
    np.testing.assert_allclose(s.mean, [0.5 + 0.2 * y_w[0], 0.5 + 0.2 * y_w[1]], rtol=1e-14)
    # C = I: C^(-1/2) <y>_w = <y>_w; p_sigma from 0
    p_sigma = math.sqrt(p.c_sigma * (2 - p.c_sigma) * p.mu_eff) * y_w
    np.testing.assert_allclose(s.p_sigma, p_sigma, rtol=1e-14)
    norm = float(np.hypot(*p_sigma))
    assert s.sigma == pytest.approx(
        0.2 * math.exp(p.c_sigma / p.d_sigma * (norm / p.chi_n - 1)), rel=1e-14
    )
    # h_sigma: ||p_sigma|| / sqrt(1 - (1 - c_sigma)^2) against (1.4 + 2/3) chi_n
    h = norm / math.sqrt(1 - (1 - p.c_sigma) ** 2) < (1.4 + 2 / 3) * p.chi_n
    assert h  # 0.75 / 0.80 < 2.6: the path is short
    p_c = math.sqrt(p.c_c * (2 - p.c_c) * p.mu_eff) * y_w
    np.testing.assert_allclose(s.p_c, p_c, rtol=1e-14)
    # negative weights rescaled by n / ||y||^2: y_3 = (1, 1) -> 2/2 = 1, y_4 -> 2/4
    w_circ = [w[0], w[1], w[2] * 1.0, w[3] * 0.5]
    decay = 1 - p.c_1 - p.c_mu * float(w.sum())
    C = decay * np.eye(2) + p.c_1 * np.outer(p_c, p_c)
    for wi, yi in zip(w_circ, y, strict=True):
        C += p.c_mu * wi * np.outer(yi, yi)
    np.testing.assert_allclose(s.C, C, rtol=1e-13)
    np.testing.assert_allclose(s.B @ np.diag(s.d**2) @ s.B.T, C, rtol=1e-12, atol=1e-15)
    assert s.g == 1


def test_a_long_path_stalls_p_c_and_adds_the_delta_term() -> None:
    p = Parameters.default(4, 2)
    s = Strategy(np.zeros(2), 1.0, p)
    s.p_sigma = np.array([20.0, 0.0])  # far beyond the h_sigma threshold
    s.p_c = np.array([0.0, 1.0])
    y = np.zeros((4, 2))
    s.update(y)
    np.testing.assert_allclose(s.p_c, [0.0, 1 - p.c_c], rtol=1e-14)  # h_sigma = 0
    delta = p.c_c * (2 - p.c_c)
    decay = 1 + p.c_1 * delta - p.c_1 - p.c_mu * float(p.weights.sum())
    C = decay * np.eye(2) + p.c_1 * np.outer(s.p_c, s.p_c)
    np.testing.assert_allclose(s.C, C, rtol=1e-13)


def test_shorten_caps_the_mahalanobis_length_of_repaired_steps() -> None:
    y = np.array([[10.0, 0.0], [0.1, 0.0]])
    cap = math.sqrt(2) + 1.0  # sqrt(L) + 2 L / (L + 2) at L = 2
    out = shorten(y, np.array([10.0, 0.1]), 2)
    np.testing.assert_allclose(out, [[cap, 0.0], [0.1, 0.0]], rtol=1e-15)


def test_tell_ranks_by_debs_rules_feasible_first() -> None:
    # the infeasible children have the lowest objectives (0 and 1); Deb's rules rank the
    # feasible ones first (by objective: child 2, then child 1), then the infeasible ones
    op = CMA(real_run(2, 4), CMASettings(sigma=0.1))
    pop = np.full((4, 2), 0.5)
    ctx = Context(population=pop, ranks=np.arange(4), progress=0.0, encoding="real")
    children = op(np.random.default_rng(3), pop[None, :, :], ctx)[0]
    objective = np.array([0.0, 5.0, 3.0, 1.0])
    violation = np.array([0.2, 0.0, 0.0, 0.1])
    before = op.strategy
    assert before is not None
    mean = before.mean.copy()
    op.tell(
        np.random.default_rng(0),
        Outcome(
            generation=2,
            population=pop,
            objective=np.zeros(4),
            violation=np.zeros(4),
            parents=np.zeros((1, 4), dtype=np.intp),
            lineage=np.arange(4),
            children=children,
            child_objective=objective,
            child_violation=violation,
            survivors=np.arange(4),
        ),
    )
    # mu = 2: the mean moves to w_1 child 2 + w_2 child 1 (both feasible; 3.0 < 5.0)
    w = op.params.weights
    np.testing.assert_allclose(
        op.strategy.mean, mean + w[0] * (children[2] - mean) + w[1] * (children[1] - mean)
    )


def ellipsoid(X: NDArray[np.float64]) -> Evaluation:
    """Rotated ellipsoid in 6 dimensions, condition 1e4, minimum 0 at x = 0.2."""
    n = X.shape[1]
    rotation, _ = np.linalg.qr(np.random.default_rng(7).standard_normal((n, n)))
    scale = 10.0 ** (2.0 * np.arange(n) / (n - 1))
    z = (X - 0.2) @ rotation.T
    return Evaluation(np.sum(scale * z * z, axis=1), np.zeros((X.shape[0], 1)))


def sphere(X: NDArray[np.float64]) -> Evaluation:
    return Evaluation(np.sum((X - 0.3) ** 2, axis=1), np.maximum(0.5 - X[:, :1], 0.0))


def test_cma_preset_solves_a_rotated_ellipsoid() -> None:
    s = GASettings.model_validate({"preset": "cma", "population": 10, "generations": 300})
    result = run_ga(ellipsoid, -np.ones(6), np.ones(6), s, seed=2)
    assert result.best_objective < 1e-8  # from about 1e2 at the start
    np.testing.assert_allclose(result.best_x, 0.2, atol=1e-4)


def test_cma_preset_solves_the_constrained_sphere_and_repeats_byte_for_byte() -> None:
    assert PRESETS["cma"]["crossover"]["name"] == "cma"
    assert registry.crossover_op("cma").stateful
    s = GASettings.model_validate({"preset": "cma", "population": 10, "generations": 300})
    a = run_ga(sphere, -np.ones(5), 2.0 * np.ones(5), s, seed=1)
    b = run_ga(sphere, -np.ones(5), 2.0 * np.ones(5), s, seed=1)
    # optimum x = (0.5, 0.3, 0.3, 0.3, 0.3) on the constraint x_0 >= 0.5: f = 0.04
    assert a.feasible and a.best_objective == pytest.approx(0.04, abs=1e-6)
    np.testing.assert_array_equal(a.history.mean_objective, b.history.mean_objective)
    assert a.best_x.tobytes() == b.best_x.tobytes()
    c = run_ga(sphere, -np.ones(5), 2.0 * np.ones(5), s, seed=2)
    assert c.best_x.tobytes() != a.best_x.tobytes()


def test_samples_outside_the_box_are_clipped_and_the_mean_stays_inside() -> None:
    s = GASettings.model_validate(
        {"preset": "cma", "population": 8, "generations": 60, "crossover": {"sigma": 1.0}}
    )
    # optimum at a corner outside the box: every run presses against the bound
    corner = lambda X: Evaluation(np.sum((X + 5.0) ** 2, axis=1), np.zeros((X.shape[0], 1)))  # noqa: E731
    result = run_ga(corner, np.zeros(3), np.ones(3), s, seed=4)
    np.testing.assert_allclose(result.best_x, 0.0, atol=1e-6)


def test_too_few_offspring_is_refused() -> None:
    with pytest.raises(ValueError, match="at least 2 offspring"):
        Parameters.default(1, 3)


def test_a_collapsed_distribution_restarts_at_the_best_member() -> None:
    op = CMA(real_run(2, 4), CMASettings(sigma=0.1, tol_x=0.05))
    pop = np.array([[0.9, 0.9], [0.2, 0.7], [0.5, 0.5], [0.1, 0.1]])
    ranks = np.array([3, 0, 1, 2])  # member 1 is the best
    ctx = Context(population=pop, ranks=ranks, progress=0.0, encoding="real")
    rng = np.random.default_rng(0)
    op(rng, pop[None, :, :], ctx)
    assert op.strategy is not None and op.restarts == 0
    np.testing.assert_array_equal(op.strategy.mean, pop[1])  # the start: the best member
    op.strategy.mean = np.array([0.4, 0.4])
    op.strategy.sigma = 0.01  # sigma sqrt(max eig C) = 0.01 < tol_x
    op(rng, pop[None, :, :], ctx)
    assert op.restarts == 1 and op.strategy.sigma == 0.1
    np.testing.assert_array_equal(op.strategy.mean, pop[1])
    np.testing.assert_array_equal(op.strategy.C, np.eye(2))
    op.strategy.d = np.array([1.0, 1e-8])  # condition 1e16 > max_condition
    op(rng, pop[None, :, :], ctx)
    assert op.restarts == 2
