"""The operator registry: built-ins by name, third-party operators through entry points."""

from __future__ import annotations

import importlib.metadata
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray
from pydantic import Field

from jerkplan.ga import PRESETS, GASettings, registry, run_ga
from jerkplan.ga.operators.base import (
    ALL_ENCODINGS,
    OPERATOR_KINDS,
    REAL_ENCODING,
    Context,
    CrossoverOperator,
    MutationOperator,
    OperatorSettings,
)
from jerkplan.ga.types import Evaluation


class MidpointSettings(OperatorSettings):
    weight: float = Field(0.5, ge=0.0, le=1.0)


def midpoint(
    rng: np.random.Generator, parents: NDArray[Any], ctx: Context, s: MidpointSettings
) -> NDArray[Any]:
    a, b = parents[0], parents[1]
    return np.stack([s.weight * a + (1 - s.weight) * b, (1 - s.weight) * a + s.weight * b])


MIDPOINT = CrossoverOperator(
    name="midpoint", settings_model=MidpointSettings, encodings=REAL_ENCODING, function=midpoint
)


def bad_shape(rng: np.random.Generator, g: NDArray[Any], ctx: Context, s: Any) -> NDArray[Any]:
    return g[:, :-1]


BAD = MutationOperator(
    name="truncate", settings_model=OperatorSettings, encodings=ALL_ENCODINGS, function=bad_shape
)


class FakeEntryPoint:
    def __init__(self, name: str, obj: object) -> None:
        self.name, self.value, self._obj, self.loads = name, f"fake_plugin:{name}", obj, 0

    def load(self) -> object:
        self.loads += 1
        return self._obj


@pytest.fixture
def plugins(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[FakeEntryPoint]]:
    eps = [FakeEntryPoint("midpoint", MIDPOINT), FakeEntryPoint("truncate", BAD)]

    def entry_points(*, group: str) -> list[FakeEntryPoint]:
        return eps if group == registry.ENTRY_POINT_GROUP else []

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    registry._reset_plugins()
    yield eps
    registry._reset_plugins()


def test_builtin_lookup_does_not_load_entry_points(plugins: list[FakeEntryPoint]) -> None:
    registry.get("crossover", "sbx")
    assert all(ep.loads == 0 for ep in plugins)


def test_entry_point_operator_is_found_by_name_and_loaded_once(
    plugins: list[FakeEntryPoint],
) -> None:
    assert registry.get("crossover", "midpoint") is MIDPOINT
    assert registry.get("crossover", "midpoint") is MIDPOINT
    assert plugins[0].loads == 1 and plugins[1].loads == 0  # only the name asked for
    assert "midpoint" in registry.names("crossover")


def test_plugin_usable_from_settings_with_validated_settings(
    plugins: list[FakeEntryPoint],
) -> None:
    s = GASettings.model_validate(
        {
            "crossover": {"name": "midpoint", "weight": 0.25},
            "selection": "tournament",
            "population": 10,
            "generations": 5,
        }
    )
    assert s.crossover.as_dict() == {"name": "midpoint", "weight": 0.25}

    def fit(X: NDArray[np.float64]) -> Evaluation:
        return Evaluation(np.sum(X**2, axis=1), np.zeros((X.shape[0], 0)))

    r = run_ga(fit, -np.ones(3), np.ones(3), s, seed=0)
    assert r.generations_run == 5


def test_plugin_settings_errors_name_the_field(plugins: list[FakeEntryPoint]) -> None:
    from jerkplan.errors import InputError
    from jerkplan.ga import parse_ga_settings

    with pytest.raises(InputError) as err:
        parse_ga_settings({"crossover": {"name": "midpoint", "weight": 2}})
    assert err.value.field == "ga.crossover.weight"


def test_plugin_returning_wrong_shape_is_caught(plugins: list[FakeEntryPoint]) -> None:
    s = GASettings.model_validate({"mutation": "truncate", "population": 10, "generations": 3})

    def fit(X: NDArray[np.float64]) -> Evaluation:
        return Evaluation(np.sum(X**2, axis=1), np.zeros((X.shape[0], 0)))

    with pytest.raises(TypeError, match="mutation 'truncate' returned"):
        run_ga(fit, -np.ones(3), np.ones(3), s, seed=0)


def test_entry_point_that_is_not_an_operator_is_ignored_with_warning(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    eps = [FakeEntryPoint("junk", object())]
    monkeypatch.setattr(importlib.metadata, "entry_points", lambda *, group: eps)
    registry._reset_plugins()
    try:
        with pytest.warns(UserWarning, match="not a jerkplan operator"), pytest.raises(KeyError):
            registry.get("crossover", "junk")
    finally:
        registry._reset_plugins()


def test_entry_point_cannot_shadow_builtin(monkeypatch: pytest.MonkeyPatch) -> None:
    impostor = CrossoverOperator(
        name="sbx", settings_model=MidpointSettings, encodings=REAL_ENCODING, function=midpoint
    )
    eps = [FakeEntryPoint("sbx", impostor)]
    monkeypatch.setattr(importlib.metadata, "entry_points", lambda *, group: eps)
    registry._reset_plugins()
    try:
        with pytest.warns(UserWarning, match="shadow"):
            registry.names("crossover")
        assert registry.get("crossover", "sbx") is not impostor
    finally:
        registry._reset_plugins()


def test_unknown_name_lists_known_operators() -> None:
    with pytest.raises(KeyError, match=r"unknown selection operator 'best'; known: .*tournament"):
        registry.get("selection", "best")


def test_register_in_process() -> None:
    registry.register(MIDPOINT)
    try:
        assert registry.get("crossover", "midpoint") is MIDPOINT
        with pytest.raises(ValueError, match="already registered"):
            registry.register(MIDPOINT)
    finally:
        registry.unregister("crossover", "midpoint")


def test_catalogue_lists_every_builtin_with_defaults() -> None:
    cat = registry.catalogue()
    assert set(cat) == {"selection", "crossover", "mutation", "inversion", "survival"}
    assert {"generational", "plus", "parent"} <= set(cat["survival"])
    assert cat["crossover"]["sbx"]["settings"] == {
        "probability": 0.9,
        "eta": 15.0,
        "per_variable": 0.5,
    }
    assert cat["mutation"]["bit-flip"]["encodings"] == ["binary", "gray"]
    assert cat["crossover"]["lshade"]["stateful"] and not cat["crossover"]["de"]["stateful"]


@pytest.fixture
def no_plugins(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """No entry point installed and none registered: what a bare ``pip install jerkplan`` has."""
    monkeypatch.setattr(importlib.metadata, "entry_points", lambda *, group: [])
    registry._reset_plugins()
    yield
    registry._reset_plugins()


def test_the_builtin_operators_are_exactly_those_the_presets_use(no_plugins: None) -> None:
    field = {"survival": "replacement"}
    for kind in OPERATOR_KINDS:
        used = set()
        for preset in PRESETS.values():
            value = preset[field.get(kind, kind)]
            used.add(value if isinstance(value, str) else value["name"])
        assert set(registry.names(kind)) == used, kind


@pytest.mark.parametrize(("kind", "name"), sorted(registry.RETIRED))
def test_a_retired_name_is_refused_with_where_it_went(
    no_plugins: None, kind: Any, name: str
) -> None:
    with pytest.raises(KeyError) as err:
        registry.get(kind, name)
    message = err.value.args[0]
    assert message.startswith(f"{kind} operator '{name}' is no longer built in: ")
    where = registry.RETIRED[(kind, name)]
    assert where in message and name not in registry.names(kind)
    if "plug-in" in where:
        assert "jerkplan-example-operators" in message
        assert "pip install plugins/jerkplan-example-operators" in message


def test_a_retired_name_is_a_plugins_again_once_registered(no_plugins: None) -> None:
    blend = CrossoverOperator(
        name="blend", settings_model=MidpointSettings, encodings=REAL_ENCODING, function=midpoint
    )
    registry.register(blend)
    assert registry.get("crossover", "blend") is blend
