"""The two engines' shared generation (jerkplan.ga.generation) left every result as it was.

The digests were recorded with the engines as they stood before the shared module
(commit ca06056, each engine with its own population record and evaluator): same seed,
same bytes, for every preset, in both engines.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from jerkplan.ga import GASettings, run_ga
from jerkplan.ga.moea import FrontEvaluation, run_front_ga
from jerkplan.ga.types import Evaluation

LOWER, UPPER = np.zeros(5), np.ones(5)
START = np.full((1, 5), 0.5)


def _single(X: np.ndarray) -> Evaluation:
    """A multimodal objective with two constraints x_0, x_1 <= 0.8."""
    objective = np.sum((X - 0.3) ** 2, axis=1) + np.sin(5.0 * X[:, 0])
    return Evaluation(objective, np.maximum(X[:, :2] - 0.8, 0.0))


def _front(X: np.ndarray) -> FrontEvaluation:
    """ZDT1 with the constraint x_1 >= 0.2."""
    f1 = X[:, 0]
    g = 1.0 + 9.0 * X[:, 1:].mean(axis=1)
    f2 = g * (1.0 - np.sqrt(f1 / g))
    return FrontEvaluation(np.stack([f1, f2], axis=1), np.maximum(0.2 - X[:, 1:2], 0.0))


def _digest(*arrays: object) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.asarray(a).tobytes())
    return h.hexdigest()[:16]


RECORDED = {
    ("single", "paper"): "ab7be74288a2b8df",
    ("single", "default"): "963c7748b71a4eee",
    ("single", "nsga2"): "25d239112bd66970",
    ("single", "front"): "fc9ed95b4380c872",
    ("front", "paper"): "fabda7908badc5c8",
    ("front", "default"): "f89b9c78167ea619",
    ("front", "nsga2"): "544b442035e497d8",
    ("front", "front"): "7fe3e3e3b2fe65cc",
}


@pytest.mark.parametrize(("engine", "preset"), sorted(RECORDED))
def test_same_seed_same_bytes_as_before_the_shared_generation(engine: str, preset: str) -> None:
    settings = GASettings.model_validate({"preset": preset, "population": 20, "generations": 25})
    if engine == "single":
        r = run_ga(_single, LOWER, UPPER, settings, seed=3, initial=START)
        got = _digest(
            r.best_x,
            r.best_violation,
            r.history.best_objective,
            r.history.mean_objective,
            r.evaluations,
        )
    else:
        f = run_front_ga(_front, LOWER, UPPER, settings, seed=5, initial=START)
        hv = [h.hypervolume for h in f.history]
        got = _digest(f.x, f.objectives, f.violation, f.reference, hv, f.evaluations)
    assert got == RECORDED[(engine, preset)]
