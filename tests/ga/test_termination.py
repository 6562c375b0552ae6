"""Stop criteria (jerkplan.ga.termination) by hand, and in both engines alike."""

from __future__ import annotations

import time

import numpy as np
import pytest

from jerkplan.ga import GASettings, run_ga
from jerkplan.ga.termination import (
    Deadline,
    Evaluations,
    Generations,
    Progress,
    Stall,
    Target,
    Termination,
    most_generations,
)
from jerkplan.ga.types import Evaluation

LOWER, UPPER = np.zeros(4), np.ones(4)


def _progress(**changes: object) -> Progress:
    base: dict[str, object] = {
        "generation": 5,
        "evaluations": 500,
        "next_cost": 100,
        "stalled_generations": 0,
        "stalled_evaluations": 0,
        "best_objective": None,
    }
    return Progress(**{**base, **changes})  # type: ignore[arg-type]


def test_each_criterion_fires_exactly_at_its_threshold() -> None:
    assert not Target(1.0).reached(_progress(best_objective=None))  # nothing feasible yet
    assert Target(1.0).reached(_progress(best_objective=1.0))
    assert not Target(1.0).reached(_progress(best_objective=1.0 + 1e-12))
    assert Stall(3, None).reached(_progress(stalled_generations=3))
    assert not Stall(3, None).reached(_progress(stalled_generations=2, stalled_evaluations=10**6))
    assert Stall(None, 200).reached(_progress(stalled_evaluations=200))
    assert not Stall(None, None).reached(_progress(stalled_generations=10**6))
    assert Generations(5).reached(_progress(generation=5))
    assert not Generations(6).reached(_progress(generation=5))
    # the next generation (100) would take 500 evaluations to 600
    assert not Evaluations(600).reached(_progress())
    assert Evaluations(599).reached(_progress())
    assert Deadline(time.perf_counter() - 1.0).reached(_progress())
    assert not Deadline(time.perf_counter() + 60.0).reached(_progress())


def test_the_first_criterion_reached_names_the_stop() -> None:
    termination = Termination((Stall(2, None), Generations(5)))
    assert termination.reason(_progress(generation=5, stalled_generations=2)) == "stall"
    assert termination.reason(_progress(generation=5)) == "generations"
    assert termination.reason(_progress(generation=4)) is None


def test_a_front_refuses_a_target_and_one_objective_takes_it() -> None:
    settings = GASettings.model_validate({"preset": "default", "target": 0.5})
    one = Termination.of(settings, objectives=1)
    assert [c.reason for c in one.criteria] == ["target", "stall", "generations"]
    with pytest.raises(ValueError, match="front has no single objective"):
        Termination.of(settings, objectives=2)
    with pytest.raises(ValueError, match="front has no single objective"):
        run_ga(_front, LOWER, UPPER, settings, objectives=2, seed=1)


def test_a_front_stalls_on_its_hypervolume_and_one_objective_on_its_best() -> None:
    settings = GASettings.model_validate({"preset": "default", "stall_generations": 4})
    one = Termination.of(settings, objectives=1)
    front = Termination.of(settings, objectives=2)
    assert [c.reason for c in one.criteria] == ["stall", "generations"]
    assert [c.reason for c in front.criteria] == ["hypervolume-stall", "generations"]
    # the same record of stalled generations ends both, each under its own name
    stalled = _progress(generation=10, stalled_generations=4)
    assert one.reason(stalled) == "stall" and front.reason(stalled) == "hypervolume-stall"
    assert front.reason(_progress(generation=10, stalled_generations=3)) is None


def _single(X: np.ndarray) -> Evaluation:
    return Evaluation(np.sum((X - 0.3) ** 2, axis=1), np.zeros((X.shape[0], 0)))


def _front(X: np.ndarray) -> Evaluation:
    f1 = X[:, 0]
    f2 = (1.0 + X[:, 1:].sum(axis=1)) * (1.0 - np.sqrt(f1))
    return Evaluation(np.stack([f1, f2], axis=1), np.zeros((X.shape[0], 0)))


def _run(engine: str, settings: GASettings, **stops: object) -> tuple[str, int]:
    """(stop_reason, evaluations) of one short run in ``engine``."""
    if engine == "single":
        r = run_ga(_single, LOWER, UPPER, settings, seed=2, **stops)  # type: ignore[arg-type]
        return r.stop_reason, r.evaluations
    f = run_ga(_front, LOWER, UPPER, settings, objectives=2, seed=2, **stops)  # type: ignore[arg-type]
    return f.stop_reason, f.evaluations


@pytest.mark.parametrize("engine", ["single", "front"])
@pytest.mark.parametrize("cap", [20, 73, 400])
def test_both_engines_stop_at_the_evaluation_cap_without_passing_it(engine: str, cap: int) -> None:
    preset = "default" if engine == "single" else "nsga2"
    settings = GASettings.model_validate(
        {"preset": preset, "population": 20, "generations": 1000, "stall_generations": None}
    )
    reason, evaluations = _run(engine, settings, max_evaluations=cap)
    assert reason == "max-evaluations"
    # the initial population (20) is always judged; after it no generation passes the cap
    assert evaluations <= max(cap, 20)
    assert evaluations + settings.offspring > cap


@pytest.mark.parametrize("engine", ["single", "front"])
def test_both_engines_stop_at_a_passed_deadline_after_the_first_population(engine: str) -> None:
    preset = "default" if engine == "single" else "nsga2"
    settings = GASettings.model_validate({"preset": preset, "population": 20})
    reason, evaluations = _run(engine, settings, deadline=time.perf_counter() - 1.0)
    assert (reason, evaluations) == ("time-limit", 20)


@pytest.mark.parametrize(
    ("cap", "expected"),
    [(None, 600), (20, 1), (39, 1), (40, 2), (99, 4), (20 + 20 * 7, 8), (10**9, 600)],
)
def test_most_generations_follows_the_evaluation_cap(cap: int | None, expected: int) -> None:
    # population 20, 20 offspring a generation: the initial population, then one generation
    # for every 20 evaluations the cap leaves
    settings = GASettings.model_validate(
        {"preset": "default", "population": 20, "generations": 600}
    )
    assert most_generations(settings, cap) == expected
    if cap is not None and cap >= 20:
        unlimited = settings.model_copy(update={"stall_generations": None})
        ran = run_ga(_single, LOWER, UPPER, unlimited, seed=1, max_evaluations=cap)
        assert ran.generations_run == expected  # the run it describes takes exactly that
