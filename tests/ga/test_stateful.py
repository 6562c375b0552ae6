"""Per-run operator instances, the Context and Outcome they see, and survival operators."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, ClassVar

import numpy as np
import pytest
from jerkplan_example_operators import OneFifthMutation, OneFifthSettings
from numpy.typing import NDArray

from jerkplan.ga import Evaluation, GASettings, ranking, registry, run_ga
from jerkplan.ga.operators.base import (
    ALL_ENCODINGS,
    REAL_ENCODING,
    Context,
    Genome,
    MutationOperator,
    NoSettings,
    Outcome,
    Pool,
    RunInfo,
    SurvivalOperator,
)
from jerkplan.ga.operators.mutation import PolynomialSettings

D = 4
LOWER, UPPER = -np.ones(D), 2.0 * np.ones(D)


def sphere(X: NDArray[np.float64]) -> Evaluation:
    return Evaluation(np.sum((X - 0.3) ** 2, axis=1), np.maximum(0.5 - X[:, :1], 0.0))


class Probe:
    """A stateful mutation that changes nothing and records what it is shown."""

    made: ClassVar[list[Probe]] = []

    def __init__(self, run: RunInfo, settings: NoSettings) -> None:
        self.run = run
        self.contexts: list[Context] = []
        self.outcomes: list[Outcome] = []
        self.calls = 0
        Probe.made.append(self)

    def __call__(self, rng: np.random.Generator, genomes: Genome, context: Context) -> Genome:
        self.calls += 1
        self.contexts.append(context)
        return genomes

    def tell(self, rng: np.random.Generator, outcome: Outcome) -> None:
        self.outcomes.append(outcome)


PROBE = MutationOperator(
    name="probe", settings_model=NoSettings, encodings=ALL_ENCODINGS, factory=Probe
)


def probing_one_fifth(run: RunInfo, settings: OneFifthSettings) -> OneFifthMutation:
    made = OneFifthMutation(run, settings)
    FIFTHS.append(made)
    return made


FIFTHS: list[OneFifthMutation] = []
FIFTH_PROBE = MutationOperator(
    name="fifth-probe",
    settings_model=OneFifthSettings,
    encodings=REAL_ENCODING,
    factory=probing_one_fifth,
)


@pytest.fixture
def registered() -> Iterator[None]:
    registry.register(PROBE, replace=True)
    registry.register(FIFTH_PROBE, replace=True)
    Probe.made.clear()
    FIFTHS.clear()
    yield
    registry.unregister("mutation", "probe")
    registry.unregister("mutation", "fifth-probe")


def settings(**over: Any) -> GASettings:
    return GASettings.model_validate({"population": 12, "generations": 8, **over})


def test_each_run_gets_a_fresh_instance_and_results_repeat(registered: None) -> None:
    s = settings(mutation={"name": "fifth-probe", "sigma": 0.2, "probability": 1.0})
    first = run_ga(sphere, LOWER, UPPER, s, seed=5)
    other = run_ga(sphere, LOWER, UPPER, s, seed=6)  # moves its own instance's sigma
    again = run_ga(sphere, LOWER, UPPER, s, seed=5)
    assert len(FIFTHS) == 3 and len({id(f) for f in FIFTHS}) == 3
    assert FIFTHS[0].history == FIFTHS[2].history != FIFTHS[1].history
    assert len(FIFTHS[0].history) == 8 and FIFTHS[0].history[0] == 0.2
    assert FIFTHS[0].history[-1] != 0.2  # it did adapt
    np.testing.assert_array_equal(first.best_x, again.best_x)
    for field in ("best_objective", "mean_objective", "best_violation", "feasible_fraction"):
        np.testing.assert_array_equal(getattr(first.history, field), getattr(again.history, field))
    assert not np.array_equal(first.history.mean_objective, other.history.mean_objective)


def test_stateful_declaration_cannot_be_called_without_starting() -> None:
    fifth = registry.mutation_op("one-fifth")
    g = np.full((3, D), 0.5)
    with pytest.raises(TypeError, match="is stateful"):
        fifth(np.random.default_rng(0), g, Context(g, np.arange(3), 0.0, "real"), fifth.settings())


def test_declaration_needs_exactly_one_of_function_and_factory() -> None:
    with pytest.raises(TypeError, match="exactly one of function and factory"):
        MutationOperator(name="x", settings_model=NoSettings, encodings=ALL_ENCODINGS)


@pytest.mark.parametrize("replacement", ["parent", "plus", "generational"])
def test_context_and_outcome_describe_the_generation(registered: None, replacement: str) -> None:
    evaluated: list[Evaluation] = []

    def fit(X: NDArray[np.float64]) -> Evaluation:
        evaluated.append(sphere(X))
        return evaluated[-1]

    s = settings(mutation="probe", replacement=replacement, generation_gap=0.5)
    run_ga(fit, LOWER, UPPER, s, seed=2)
    (probe,) = Probe.made
    P, n = s.population, s.offspring
    assert probe.run.population == P and probe.run.offspring == n and probe.run.length == D
    assert probe.calls == len(probe.outcomes) == s.generations - 1
    # generation 1: the context holds the initial population's objectives and violations
    ctx0 = probe.contexts[0]
    np.testing.assert_array_equal(ctx0.objective, evaluated[0].objective)
    np.testing.assert_array_equal(ctx0.violation, evaluated[0].violation[:, 0])
    assert ctx0.generation == 1 and ctx0.lineage.shape == (n,)
    for g, out in enumerate(probe.outcomes):
        ctx, after = probe.contexts[g], (probe.contexts[g + 1] if g + 1 < probe.calls else None)
        assert out.generation == g + 2
        np.testing.assert_array_equal(out.population, ctx.population)
        np.testing.assert_array_equal(out.parents, ctx.parents)
        np.testing.assert_array_equal(out.lineage, ctx.lineage)
        np.testing.assert_array_equal(out.child_objective, evaluated[g + 1].objective)
        np.testing.assert_array_equal(out.parent_objective, ctx.objective[ctx.lineage])
        assert out.survived.sum() + out.kept.sum() == P  # survival returns no duplicates
        if after is not None:  # the next population is exactly the survivors
            pool = np.concatenate([out.population, out.children])
            np.testing.assert_array_equal(after.population, pool[out.survivors])
        if replacement == "parent":  # a surviving child is never worse than its parent
            ok = ranking.not_worse(
                out.child_objective, out.child_violation, out.parent_objective, out.parent_violation
            )
            assert np.all(ok[out.survived])
            np.testing.assert_array_equal(out.kept[out.lineage[out.survived]], False)


def pool(obj: list[float], cv: list[float], lineage: list[int], P: int, elitism: int = 0) -> Pool:
    n = len(obj)
    return Pool(
        genomes=np.arange(n, dtype=np.float64)[:, None],
        objective=np.array(obj),
        violation=np.array(cv),
        lineage=np.array(lineage, dtype=np.intp),
        size=P,
        elitism=elitism,
    )


def survive(name: str, p: Pool) -> list[int]:
    op = registry.survival_op(name)
    run = RunInfo(1, p.size, len(p.lineage), 2, "real", 1, 1)
    out: NDArray[np.intp] = op.start(run, op.settings())(np.random.default_rng(0), p)
    return out.tolist()


def test_parent_survival_on_a_hand_made_pool() -> None:
    # parents 0..2: (3, 0), (1, 0), (0, 0.5); children 3..6 of parents 0, 0, 1, 2
    p = pool([3, 1, 0, 2, 3, 1, 5], [0, 0, 0.5, 0, 0, 0, 0.2], [0, 0, 1, 2], P=3)
    # parent 0 meets its best child 3 (2 < 3); parent 1 meets 5 (tie 1 = 1: the child
    # wins); parent 2 meets 6 (violation 0.2 < 0.5 wins although its objective is worse)
    assert survive("parent", p) == [3, 5, 6]
    p = pool([3, 1, 0, 4, 1.5, 5], [0, 0, 0.1, 0, 0, 0.2], [0, 1, 2], P=3)
    assert survive("parent", p) == [0, 1, 2]  # every child worse than its parent


def test_plus_and_generational_survival_on_a_hand_made_pool() -> None:
    p = pool([3, 1, 0, 2, 0.5, 4], [0, 0, 0.5, 0, 0, 0], [0, 1, 2], P=3)
    assert survive("plus", p) == [4, 1, 3]  # best three of all, best first
    assert survive("generational", p) == [4, 3, 5]  # gap 1, no elitism: all children
    elite = pool([3, 1, 0, 2, 0.5, 4], [0, 0, 0.5, 0, 0, 0], [0, 1, 2], P=3, elitism=1)
    assert survive("generational", elite) == [1, 4, 3]


def test_survival_plugin_returning_bad_indices_is_caught() -> None:
    def everyone_is_child_zero(rng: np.random.Generator, p: Pool, s: NoSettings) -> Any:
        return np.full(p.size, p.objective.shape[0])

    bad = SurvivalOperator(
        name="bad",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=everyone_is_child_zero,
    )
    registry.register(bad)
    try:
        with pytest.raises(ValueError, match="survival 'bad' returned an index outside"):
            run_ga(sphere, LOWER, UPPER, settings(replacement="bad"), seed=0)
    finally:
        registry.unregister("survival", "bad")


def test_stateless_operator_still_usable_directly() -> None:
    op = registry.mutation_op("polynomial")
    g = np.full((5, D), 0.5)
    ctx = Context(g, np.arange(5), 0.0, "real")
    out = op(np.random.default_rng(0), g, ctx, PolynomialSettings())
    assert out.shape == g.shape
