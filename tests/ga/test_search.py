"""The GA engine: determinism, Deb's rules, elitism, termination, interruption."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from jerkplan.ga import Evaluation, GASettings, GenerationRecord, ranking, run_ga
from jerkplan.ga.types import SearchResult

D = 5
LOWER, UPPER = -np.ones(D), 2.0 * np.ones(D)


def sphere(X: NDArray[np.float64]) -> Evaluation:
    """min |x - 0.3|^2 with one constraint x_0 >= 0.5 (optimum 0.04 at x_0 = 0.5)."""
    return Evaluation(
        objectives=np.sum((X - 0.3) ** 2, axis=1),
        violation=np.maximum(0.5 - X[:, :1], 0.0),
    )


def small(**over: Any) -> GASettings:
    return GASettings.model_validate({"population": 20, "generations": 30, **over})


# --- Deb's feasibility rules -------------------------------------------------------------


def test_deb_rules_order_hand_made_cases() -> None:
    obj = np.array([5.0, 1.0, 3.0, 0.5, 2.0, 9.0])
    cv = np.array([0.0, 0.2, 0.0, 0.1, 0.2, 0.0])
    # feasible by objective (5: 9.0? no) -> 2 (3.0), 0 (5.0), 5 (9.0); then infeasible by cv:
    # 3 (0.1), then 1 and 4 tie on cv 0.2 -> smaller objective first: 1 (1.0), 4 (2.0)
    assert ranking.order(obj, cv, "deb").tolist() == [2, 0, 5, 3, 1, 4]


def test_feasible_beats_infeasible_with_better_objective() -> None:
    assert ranking.is_better(100.0, 0.0, -100.0, 1e-9, "deb", 1.0)
    assert not ranking.is_better(-100.0, 1e-9, 100.0, 0.0, "deb", 1.0)


def test_penalty_orders_by_penalised_objective() -> None:
    obj = np.array([5.0, 1.0, 3.0])
    cv = np.array([0.0, 0.1, 0.01])
    # 5, 1 + 100 * 0.1 = 11, 3 + 1 = 4
    assert ranking.order(obj, cv, "penalty", 100.0).tolist() == [2, 0, 1]


def test_nan_counts_as_worst() -> None:
    obj, _viol, total = ranking.clean(np.array([np.nan, 1.0]), np.array([[0.0], [np.nan]]))
    assert obj[0] == np.inf and total[1] == np.inf


# --- determinism -------------------------------------------------------------------------


@pytest.mark.parametrize("preset", ["default", "paper"])
def test_same_seed_gives_identical_history(preset: str) -> None:
    s = GASettings.model_validate({"preset": preset, "population": 20, "generations": 25})
    a = run_ga(sphere, LOWER, UPPER, s, seed=7)
    b = run_ga(sphere, LOWER, UPPER, s, seed=7)
    for field in ("best_objective", "mean_objective", "best_violation", "feasible_fraction"):
        np.testing.assert_array_equal(getattr(a.history, field), getattr(b.history, field))
    np.testing.assert_array_equal(a.best_x, b.best_x)
    assert a.seed == 7


def test_two_seeds_differ() -> None:
    a = run_ga(sphere, LOWER, UPPER, small(), seed=1)
    b = run_ga(sphere, LOWER, UPPER, small(), seed=2)
    assert not np.array_equal(a.history.mean_objective, b.history.mean_objective)


# --- elitism and replacement -------------------------------------------------------------


def deb_not_worse(stats: list[tuple[float, float]]) -> bool:
    """Each (objective, total violation) pair is not worse than the one before."""
    return all(
        not ranking.is_better(o0, c0, o1, c1, "deb", 1.0)
        for (o0, c0), (o1, c1) in itertools.pairwise(stats)
    )


@pytest.mark.parametrize(
    "over",
    [
        {"preset": "paper", "elitism": 1},
        {"preset": "paper", "elitism": 3, "generation_gap": 0.5},
        {"preset": "default"},
        {"preset": "default", "replacement": "plus"},
    ],
)
def test_elitist_replacement_never_loses_the_best(over: dict[str, Any]) -> None:
    s = GASettings.model_validate({**over, "population": 20, "generations": 60})
    r = run_ga(sphere, LOWER, UPPER, s, seed=3)
    pairs = list(zip(r.history.best_objective, r.history.best_violation, strict=True))
    assert deb_not_worse(pairs)


def test_without_elitism_the_population_best_can_get_worse() -> None:
    # the check above can fail: the paper's full replacement loses its best sometimes
    s = GASettings.model_validate({"preset": "paper", "population": 20, "generations": 60})
    r = run_ga(sphere, LOWER, UPPER, s, seed=3)
    pairs = list(zip(r.history.best_objective, r.history.best_violation, strict=True))
    assert not deb_not_worse(pairs)
    # ... but the result is the best ever evaluated
    assert r.best_objective <= np.min(r.history.best_objective[r.history.best_violation == 0])


def test_result_is_feasible_and_near_optimum() -> None:
    r = run_ga(sphere, LOWER, UPPER, GASettings.model_validate({"generations": 200}), seed=1)
    assert r.feasible and r.best_violation.shape == (1,)
    assert r.best_objective == pytest.approx(0.04, abs=1e-6)
    assert np.all((r.best_x >= LOWER) & (r.best_x <= UPPER))


# --- counting, termination, injection ----------------------------------------------------


@pytest.mark.parametrize(
    "over", [{"preset": "paper"}, {"preset": "default"}, {"generation_gap": 0.5}]
)
def test_evaluations_match_budget(over: dict[str, Any]) -> None:
    calls: list[int] = []

    def fit(X: NDArray[np.float64]) -> Evaluation:
        calls.append(X.shape[0])
        return sphere(X)

    s = GASettings.model_validate({**over, "population": 10, "generations": 12})
    r = run_ga(fit, LOWER, UPPER, s, seed=0)
    assert r.evaluations == sum(calls) == s.budget
    assert len(calls) == r.generations_run == 12 and r.stop_reason == "generations"


def test_paper_budget_is_60000() -> None:
    assert GASettings(preset="paper").budget == 60_000
    assert GASettings(preset="default").budget == 60_000


def test_target_stops_early() -> None:
    r = run_ga(sphere, LOWER, UPPER, small(generations=500, target=0.1), seed=0)
    assert r.stop_reason == "target" and r.best_objective <= 0.1 and r.feasible
    assert r.generations_run < 500


def test_stall_stops_when_best_no_longer_improves() -> None:
    def flat(X: NDArray[np.float64]) -> Evaluation:
        return Evaluation(np.ones(X.shape[0]), np.zeros((X.shape[0], 0)))

    r = run_ga(flat, LOWER, UPPER, small(generations=500, stall_generations=4), seed=0)
    assert r.stop_reason == "stall" and r.generations_run == 5
    assert r.best_violation.shape == (0,) and r.feasible


def test_stall_in_evaluations_counts_the_evaluations_since_the_last_improvement() -> None:
    def flat(X: NDArray[np.float64]) -> Evaluation:
        return Evaluation(np.ones(X.shape[0]), np.zeros((X.shape[0], 0)))

    # nothing ever improves on the initial 20: the rule is reached once 20 + k * 10 - 20 >=
    # 35 evaluations, i.e. after k = 4 generations of 10 offspring (generation_gap 0.5)
    settings = small(generations=500, generation_gap=0.5, stall_evaluations=35)
    r = run_ga(flat, LOWER, UPPER, settings, seed=0)
    assert r.stop_reason == "stall" and r.generations_run == 5 and r.evaluations == 60


@pytest.mark.parametrize("seed", range(4))
def test_stall_in_evaluations_is_stall_in_generations_of_that_many_offspring(seed: int) -> None:
    # a second way to write the same rule: G generations of O offspring are G * O evaluations
    by_generations = small(generations=300, generation_gap=0.5, stall_generations=6)
    by_evaluations = small(
        generations=300, generation_gap=0.5, stall_generations=None, stall_evaluations=6 * 10
    )
    a = run_ga(sphere, LOWER, UPPER, by_generations, seed=seed)
    b = run_ga(sphere, LOWER, UPPER, by_evaluations, seed=seed)
    assert a.stop_reason == b.stop_reason == "stall"
    assert a.best_x.tobytes() == b.best_x.tobytes() and a.evaluations == b.evaluations


@pytest.mark.parametrize("seed", range(3))
def test_a_longer_stall_window_only_continues_the_same_run(seed: int) -> None:
    # the rule only decides when to stop: a longer window replays the shorter run's
    # generations exactly, then goes on, so its best is never worse
    def cma(window: int) -> SearchResult:
        settings = GASettings.model_validate(
            {"preset": "cma", "population": 10, "generations": 400, "stall_evaluations": window}
        )
        return run_ga(sphere, LOWER, UPPER, settings, seed=seed)

    short, long = cma(200), cma(2000)
    n = short.generations_run
    assert short.stop_reason == "stall" and long.generations_run > n
    assert long.history.best_objective[:n].tobytes() == short.history.best_objective.tobytes()
    assert long.best_objective <= short.best_objective


def test_initial_individuals_are_evaluated_first() -> None:
    x_star = np.array([[0.5, 0.3, 0.3, 0.3, 0.3]])
    seen: list[NDArray[np.float64]] = []

    def fit(X: NDArray[np.float64]) -> Evaluation:
        seen.append(X.copy())
        return sphere(X)

    r = run_ga(fit, LOWER, UPPER, small(generations=3), seed=0, initial=x_star)
    np.testing.assert_allclose(seen[0][0], x_star[0])
    assert r.best_objective == pytest.approx(0.04, abs=1e-12)


def test_initial_with_wrong_shape_is_rejected() -> None:
    with pytest.raises(ValueError, match="initial has shape"):
        run_ga(sphere, LOWER, UPPER, small(), seed=0, initial=np.zeros((2, 3)))


def test_on_generation_sees_every_generation() -> None:
    got: list[GenerationRecord] = []
    r = run_ga(sphere, LOWER, UPPER, small(generations=7), seed=0, on_generation=got.append)
    assert [g.generation for g in got] == list(range(1, 8))
    assert got[-1].evaluations == r.evaluations
    np.testing.assert_array_equal([g.best_objective for g in got], r.history.best_objective)


def test_keyboard_interrupt_returns_best_so_far() -> None:
    calls = 0
    best_seen = np.inf

    def fit(X: NDArray[np.float64]) -> Evaluation:
        nonlocal calls, best_seen
        calls += 1
        if calls == 5:
            raise KeyboardInterrupt
        ev = sphere(X)
        feas = ev.violation[:, 0] == 0
        if feas.any():
            best_seen = min(best_seen, float(ev.objective[feas].min()))
        return ev

    r = run_ga(fit, LOWER, UPPER, small(generations=100), seed=0)
    assert r.stop_reason == "interrupted"
    assert r.generations_run == 4 and r.evaluations == 4 * 20
    assert r.feasible and r.best_objective == best_seen


def test_penalty_handling_runs_and_reports_violation() -> None:
    r = run_ga(
        sphere, LOWER, UPPER, small(constraint_handling="penalty", penalty_weight=1e4), seed=0
    )
    assert r.best_violation.shape == (1,)
    assert r.history.best_objective.shape == (r.generations_run,)


@pytest.mark.parametrize("encoding", ["binary", "gray"])
def test_bit_encodings_run(encoding: str) -> None:
    s = GASettings.model_validate(
        {"preset": "paper", "encoding": encoding, "bits": 12, "population": 30, "generations": 40}
    )
    r = run_ga(sphere, LOWER, UPPER, s, seed=0)
    assert r.best_x.shape == (D,) and np.all((r.best_x >= LOWER) & (r.best_x <= UPPER))


def test_fitness_with_wrong_shapes_is_reported() -> None:
    def bad(X: NDArray[np.float64]) -> Evaluation:
        return Evaluation(np.zeros(X.shape[0] + 1), np.zeros((X.shape[0], 1)))

    with pytest.raises(ValueError, match="fitness returned objective"):
        run_ga(bad, LOWER, UPPER, small(), seed=0)
