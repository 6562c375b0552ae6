"""The two engines' shared generation (jerkplan.ga.generation) left every result as it was.

The digests were recorded with the engines as they stood before the shared module
(commit ca06056, each engine with its own population record and evaluator): same seed,
same bytes, for every preset, in both engines.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from jerkplan.ga import Encoding, GASettings, run_ga
from jerkplan.ga.generation import UNIQUE_ROUNDS, Members, breed, breed_unique
from jerkplan.ga.moea import FrontEvaluation, run_front_ga
from jerkplan.ga.startup import start_run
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


DEFAULT_AT_CA06056 = {
    "selection": {"name": "tournament", "size": 2},
    "crossover": {"name": "de", "f": 0.7, "f_spread": 0.3, "cr": 0.95, "p": 0.1},
}
"""The ``default`` preset's selection and recombination when the digests were recorded (it
has since moved to L-SHADE's adaptation, tests/ga_lshade_test.py)."""

NSGA2_AT_E6BF689 = {"selection": "shuffled-tournament"}
"""The ``nsga2`` preset's selection when the digests were recorded (it has since moved to
``crowded-tournament``, whose digests are `NSGA2_MATING_RECORDED`'s)."""

NSGA2_MATING_RECORDED = {
    ("single", "dominance-tournament"): "59ef68286cc7f0db",
    ("front", "dominance-tournament"): "b51bf5f3c4908ccc",
    ("single", "crowded-tournament"): "ce309d6475341bdc",
    ("front", "crowded-tournament"): "6d3f821d48de5b8e",
}
"""The ``nsga2`` preset with the selections that read the pool's crowding, recorded when they
were added (tests/ga_tournament_test.py checks them by hand-worked cases)."""


def _run_digest(engine: str, settings: GASettings) -> str:
    """The digest of one run of ``settings`` in ``engine`` ("single" or "front")."""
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
    return got


@pytest.mark.parametrize(("engine", "preset"), sorted(RECORDED))
def test_same_seed_same_bytes_as_before_the_shared_generation(engine: str, preset: str) -> None:
    # eliminate_duplicates (newer than the digests, on in nsga2) off: the engines as they were
    settings = GASettings.model_validate(
        {
            "preset": preset,
            "population": 20,
            "generations": 25,
            "eliminate_duplicates": False,
            **(DEFAULT_AT_CA06056 if preset == "default" else {}),
            **(NSGA2_AT_E6BF689 if preset == "nsga2" else {}),
        }
    )
    assert _run_digest(engine, settings) == RECORDED[(engine, preset)]


@pytest.mark.parametrize(("engine", "selection"), sorted(NSGA2_MATING_RECORDED))
def test_nsga2_with_the_pool_crowding_selections_same_bytes(engine: str, selection: str) -> None:
    settings = GASettings.model_validate(
        {
            "preset": "nsga2",
            "population": 20,
            "generations": 25,
            "eliminate_duplicates": False,
            "selection": selection,
        }
    )
    assert _run_digest(engine, settings) == NSGA2_MATING_RECORDED[(engine, selection)]


@pytest.mark.parametrize("engine", ["single", "front"])
def test_the_nsga2_preset_mates_by_the_pools_crowded_comparison(engine: str) -> None:
    settings = GASettings.model_validate(
        {"preset": "nsga2", "population": 20, "generations": 25, "eliminate_duplicates": False}
    )
    assert settings.selection.name == "crowded-tournament"
    assert _run_digest(engine, settings) == NSGA2_MATING_RECORDED[(engine, "crowded-tournament")]


def _start(settings: GASettings, lower: np.ndarray, upper: np.ndarray, seed: int):  # type: ignore[no-untyped-def]
    encoding = Encoding(settings.encoding, lower, upper, settings.bits)
    rng = np.random.default_rng(seed)
    start = start_run(settings, encoding, rng, seed, None)
    return encoding, rng, start


@pytest.mark.parametrize("seed", range(5))
def test_breed_unique_never_repeats_a_member_or_a_child(seed: int) -> None:
    # a coarse binary coding (3 bits, 2 parameters: 64 genomes) where plain breeding repeats
    # genomes often; the population itself holds repeats
    settings = GASettings.model_validate(
        {"preset": "paper", "population": 16, "bits": 3, "eliminate_duplicates": True}
    )
    encoding, rng, start = _start(settings, np.zeros(2), np.ones(2), seed)
    genomes = np.concatenate([start.genomes[:8], start.genomes[:8]])
    pop = Members(genomes, np.zeros((16, 1)), np.zeros((16, 0)), np.zeros(16))
    order = np.arange(16, dtype=np.intp)
    plain = breed(rng, start, settings, encoding, pop, order, np.zeros(16), 2)
    brood = breed_unique(rng, start, settings, encoding, pop, order, np.zeros(16), 2)
    assert brood.genomes.shape == plain.genomes.shape == (settings.offspring, encoding.length)
    assert brood.lineage.shape == (settings.offspring,)
    rows = {row.tobytes() for row in pop.genomes}
    children = [row.tobytes() for row in brood.genomes]
    assert len(set(children)) == len(children) and not rows & set(children)
    repeats = [row.tobytes() for row in plain.genomes]
    assert len(set(repeats)) < len(repeats) or rows & set(repeats)  # the case is not vacuous


def test_breed_unique_fills_with_repeats_when_no_new_genome_exists() -> None:
    # 1 bit, 1 parameter: two genomes in all, both in the population; a generation still
    # costs `offspring` evaluations, after UNIQUE_ROUNDS rounds of trying
    settings = GASettings.model_validate(
        {"preset": "paper", "population": 4, "bits": 1, "eliminate_duplicates": True}
    )
    encoding, rng, start = _start(settings, np.zeros(1), np.ones(1), 0)
    genomes = np.array([[0], [1], [0], [1]], dtype=np.uint8)
    pop = Members(genomes, np.zeros((4, 1)), np.zeros((4, 0)), np.zeros(4))
    brood = breed_unique(rng, start, settings, encoding, pop, np.arange(4), np.zeros(4), 2)
    assert brood.genomes.shape == (4, 1)
    assert brood.parents.shape[1] == UNIQUE_ROUNDS * start.matings


def test_eliminate_duplicates_costs_no_evaluation_and_refuses_stateful_variation() -> None:
    on = GASettings.model_validate({"preset": "nsga2", "population": 20, "generations": 10})
    assert on.eliminate_duplicates
    f = run_front_ga(_front, LOWER, UPPER, on, seed=1)
    assert f.evaluations == 20 * 10
    with pytest.raises(ValueError, match="stateful crossover operator"):
        GASettings.model_validate(
            {"preset": "default", "crossover": "shade", "eliminate_duplicates": True}
        )
