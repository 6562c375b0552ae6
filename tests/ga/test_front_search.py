"""The multi-objective GA on problems whose Pareto fronts are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.ga import GASettings, pareto, run_ga
from jerkplan.ga.types import Evaluation


def _schaffer(X: np.ndarray) -> Evaluation:
    """f1 = x^2, f2 = (x - 2)^2 on x in [-5, 5]: Pareto set x in [0, 2]."""
    x = X[:, 0]
    return Evaluation(np.stack([x**2, (x - 2.0) ** 2], axis=1), np.zeros((len(x), 0)))


def _schaffer_constrained(X: np.ndarray) -> Evaluation:
    """The same with x >= 1 (violation 1 - x): Pareto set x in [1, 2]."""
    ev = _schaffer(X)
    return Evaluation(ev.objectives, np.maximum(1.0 - X[:, :1], 0.0))


# closed form: the front f2 = (2 - sqrt f1)^2, f1 in [0, 4], under reference (4, 4):
# integral of 4 - (2 - sqrt f)^2 over [0, 4] = 4 * (2/3) * 8 - 8 = 40/3
SCHAFFER_HV = 40.0 / 3.0


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["nsga2", "front"])
def test_front_of_schaffer_problem(preset: str) -> None:
    settings = GASettings.model_validate({"preset": preset, "population": 40, "generations": 60})
    result = run_ga(_schaffer, np.array([-5.0]), np.array([5.0]), settings, objectives=2, seed=2)
    x = result.x[:, 0]
    assert result.feasible and x.size >= 20
    # every point on the Pareto set; the two extremes may overshoot its ends by a little
    # (a point just past an end is still non-dominated within the population): 1e-2 = 0.1 % box
    assert np.all((x > -1e-2) & (x < 2.0 + 1e-2))
    # 40 points spread by crowding: the staircase misses under 2 % of the exact area
    hv = pareto.hypervolume(result.objectives, [4.0, 4.0])
    assert SCHAFFER_HV * 0.98 < hv <= SCHAFFER_HV
    assert result.evaluations == 40 * 60


def test_constrained_front_keeps_to_the_feasible_set() -> None:
    settings = GASettings.model_validate({"preset": "nsga2", "population": 40, "generations": 60})
    box = np.array([-5.0]), np.array([5.0])
    result = run_ga(_schaffer_constrained, *box, settings, objectives=2, seed=4)
    x = result.x[:, 0]
    assert result.feasible
    assert np.all(x >= 1.0) and np.all(x < 2.0 + 1e-3)
    assert x.min() < 1.0 + 1e-2  # the constrained end, where the constraint is active


def test_same_seed_same_front() -> None:
    settings = GASettings.model_validate({"preset": "front", "population": 20, "generations": 15})
    a = run_ga(_schaffer, np.array([-5.0]), np.array([5.0]), settings, objectives=2, seed=9)
    b = run_ga(_schaffer, np.array([-5.0]), np.array([5.0]), settings, objectives=2, seed=9)
    assert a.x.tobytes() == b.x.tobytes() and a.objectives.tobytes() == b.objectives.tobytes()


def test_hypervolume_stall_stops_a_converged_run() -> None:
    settings = GASettings.model_validate(
        {"preset": "front", "population": 30, "generations": 2000, "stall_generations": 10}
    )
    result = run_ga(_schaffer, np.array([-5.0]), np.array([5.0]), settings, objectives=2, seed=1)
    assert result.stop_reason == "hypervolume-stall" and result.generations_run < 2000
    hv = [h.hypervolume for h in result.history]
    assert hv[-1] > 0.0


def test_hypervolume_stall_in_evaluations() -> None:
    def flat(X: np.ndarray) -> Evaluation:
        return Evaluation(np.ones((len(X), 2)), np.zeros((len(X), 0)))

    # one point, never beaten: after the initial 30 the rule is reached once k * 30 >= 75,
    # k = 3 generations
    settings = GASettings.model_validate(
        {"preset": "front", "population": 30, "generations": 2000, "stall_evaluations": 75}
    )
    result = run_ga(flat, np.array([-5.0]), np.array([5.0]), settings, objectives=2, seed=1)
    assert result.stop_reason == "hypervolume-stall" and result.evaluations == 30 + 3 * 30


@pytest.mark.parametrize("rule", [{"stall_generations": 3}, {"stall_evaluations": 75}])
def test_a_run_with_no_feasible_front_yet_does_not_stall(rule: dict[str, int]) -> None:
    def never_feasible(X: np.ndarray) -> Evaluation:
        ev = _schaffer(X)
        return Evaluation(ev.objectives, np.ones((len(X), 1)))

    settings = GASettings.model_validate(
        {"preset": "front", "population": 30, "generations": 40, **rule}
    )
    result = run_ga(
        never_feasible, np.array([-5.0]), np.array([5.0]), settings, objectives=2, seed=1
    )
    assert result.stop_reason == "generations" and result.evaluations == 30 * 40


def test_nsga2_survival_in_the_single_objective_engine() -> None:
    # with one objective, NSGA-II survival is (mu + lambda) under Deb's rules
    def sphere(X: np.ndarray) -> Evaluation:
        return Evaluation(np.sum((X - 0.3) ** 2, axis=1), np.zeros((len(X), 0)))

    settings = GASettings.model_validate({"preset": "nsga2", "population": 30, "generations": 80})
    result = run_ga(sphere, -np.ones(3), np.ones(3), settings, seed=5)
    assert result.best_objective < 1e-3
