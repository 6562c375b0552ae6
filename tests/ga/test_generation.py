"""Same seed, same bytes: short runs of every preset in both engines, and breeding.

The digests pin each run's bytes in the locked environment on the CPU they were recorded on
(tests/support/run_digests.py says why only there); a refactor of the engines must leave them as
they are.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from jerkplan.ga import Encoding, GASettings, run_ga
from jerkplan.ga.generation import UNIQUE_ROUNDS, Members, breed, breed_unique
from jerkplan.ga.startup import start_run
from jerkplan.ga.types import Evaluation
from tests.support.run_digests import recorded_digests

LOWER, UPPER = np.zeros(5), np.ones(5)
START = np.full((1, 5), 0.5)


def _single(X: np.ndarray) -> Evaluation:
    """A multimodal objective with two constraints x_0, x_1 <= 0.8."""
    objective = np.sum((X - 0.3) ** 2, axis=1) + np.sin(5.0 * X[:, 0])
    return Evaluation(objective, np.maximum(X[:, :2] - 0.8, 0.0))


def _front(X: np.ndarray) -> Evaluation:
    """ZDT1 with the constraint x_1 >= 0.2."""
    f1 = X[:, 0]
    g = 1.0 + 9.0 * X[:, 1:].mean(axis=1)
    f2 = g * (1.0 - np.sqrt(f1 / g))
    return Evaluation(np.stack([f1, f2], axis=1), np.maximum(0.2 - X[:, 1:2], 0.0))


def _digest(*arrays: object) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.asarray(a).tobytes())
    return h.hexdigest()[:16]


_SHORT = {"population": 20, "generations": 25, "eliminate_duplicates": False}

CASES: dict[str, dict[str, object]] = {
    f"{engine}/{preset}": {"engine": engine, "preset": preset, **_SHORT}
    for engine in ("single", "front")
    for preset in ("paper", "default", "nsga2", "front", "cma")
}
"""Short runs of every preset in both engines (eliminate_duplicates, newer than the first
records, off), each pinned by the digest of its result (tests/support/run_digests.py)."""


def run_digest(case: str) -> str:
    """The digest of one run of ``CASES[case]``: its result's arrays and counts."""
    spec = dict(CASES[case])
    engine = spec.pop("engine")
    settings = GASettings.model_validate(spec)
    if engine == "single":
        r = run_ga(_single, LOWER, UPPER, settings, seed=3, initial=START)
        return _digest(
            r.best_x,
            r.best_violation,
            r.history.best_objective,
            r.history.mean_objective,
            r.evaluations,
        )
    f = run_ga(_front, LOWER, UPPER, settings, objectives=2, seed=5, initial=START)
    hv = [h.hypervolume for h in f.history]
    return _digest(f.x, f.objectives, f.violation, f.reference, hv, f.evaluations)


@pytest.mark.parametrize("case", sorted(CASES))
def test_same_seed_same_bytes_as_recorded_on_the_lock(case: str) -> None:
    digests, why_not = recorded_digests()
    if why_not is not None:
        pytest.skip(why_not)
    assert run_digest(case) == digests[case]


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
    f = run_ga(_front, LOWER, UPPER, on, objectives=2, seed=1)
    assert f.evaluations == 20 * 10
    with pytest.raises(ValueError, match="stateful crossover operator"):
        GASettings.model_validate(
            {"preset": "default", "crossover": "lshade", "eliminate_duplicates": True}
        )
