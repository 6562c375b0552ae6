"""GASettings: presets, operator settings validated at their dotted path, resolved dict."""

from __future__ import annotations

from typing import Any

import pytest
from pydantic import BaseModel, ValidationError

from jerkplan.errors import InputError
from jerkplan.ga import PRESETS, GASettings, parse_ga_settings


class Problem(BaseModel):
    """Stands in for the problem-file model that embeds ``ga:``."""

    ga: GASettings


def loc_of(data: dict[str, Any]) -> tuple[str | int, ...]:
    with pytest.raises(ValidationError) as err:
        Problem.model_validate({"ga": data})
    return tuple(err.value.errors()[0]["loc"])


def test_operator_setting_error_names_dotted_path() -> None:
    assert loc_of({"crossover": {"name": "sbx", "eta": -1}}) == ("ga", "crossover", "eta")
    assert loc_of({"selection": {"name": "tournament", "size": 0}}) == ("ga", "selection", "size")


def test_unknown_operator_setting_rejected_at_its_path() -> None:
    assert loc_of({"crossover": {"name": "de", "F": 0.5}}) == ("ga", "crossover", "F")


def test_unknown_top_level_key_rejected() -> None:
    assert loc_of({"popsize": 10}) == ("ga", "popsize")


def test_parse_ga_settings_gives_input_error_with_field_and_found_value() -> None:
    with pytest.raises(InputError) as err:
        parse_ga_settings({"crossover": {"name": "sbx", "eta": -1}}, file="p.yaml")
    assert err.value.field == "ga.crossover.eta"
    assert str(err.value) == "p.yaml: ga.crossover.eta: Input should be greater than 0, found -1"


def test_unknown_operator_lists_known_ones() -> None:
    with pytest.raises(InputError) as err:
        parse_ga_settings({"mutation": "flip"})
    assert err.value.field == "ga.mutation"
    assert "unknown mutation operator 'flip'" in err.value.message
    assert "bit-flip" in err.value.message and "polynomial" in err.value.message


def test_operator_encoding_mismatch_named() -> None:
    with pytest.raises(InputError) as err:
        parse_ga_settings({"encoding": "binary"})  # default preset's crossover is DE
    assert err.value.field == "ga.crossover"
    assert err.value.message == (
        "crossover operator 'lshade' accepts encodings real, found encoding 'binary'"
    )


def test_elitism_must_be_below_population() -> None:
    assert loc_of({"population": 10, "elitism": 10}) == ("ga", "elitism")


def test_preset_fills_what_user_leaves_out() -> None:
    s = GASettings.model_validate({"preset": "paper", "population": 50})
    assert s.population == 50 and s.generations == 600 and s.encoding == "binary"
    assert s.crossover.name == "uniform" and s.crossover.settings.model_dump()["probability"] == 0.8


def test_operator_settings_merge_with_preset_when_names_agree() -> None:
    s = GASettings.model_validate({"crossover": {"p": 0.2}})
    d = s.crossover.as_dict()
    assert PRESETS["default"]["crossover"]["name"] == "lshade"
    assert d == {
        "name": "lshade",
        "memory": 6,
        "initial_f": 0.5,
        "initial_cr": 0.5,
        "p": 0.2,
        "archive": 2.6,
    }
    other = GASettings.model_validate({"crossover": "sbx", "mutation": "polynomial"})
    assert other.crossover.as_dict() == {
        "name": "sbx",
        "probability": 0.9,
        "eta": 15.0,
        "per_variable": 0.5,
    }


def test_resolved_round_trips() -> None:
    for preset in PRESETS:
        s = GASettings.model_validate({"preset": preset})
        again = GASettings.model_validate(s.resolved())
        assert again.resolved() == s.resolved()


def test_field_defaults_match_default_preset() -> None:
    built = GASettings.model_construct().model_dump(mode="json")
    assert {k: v for k, v in built.items() if k != "preset"} == PRESETS["default"]


def test_empty_and_none_give_default_preset() -> None:
    assert GASettings.model_validate({}).resolved() == GASettings().resolved()
    assert parse_ga_settings(None).resolved() == GASettings().resolved()


def test_every_preset_sets_every_field_and_is_checked(monkeypatch: pytest.MonkeyPatch) -> None:
    from jerkplan.ga import settings as settings_module

    fields = set(GASettings.model_fields) - {"preset"}
    assert all(set(values) == fields for values in PRESETS.values())
    incomplete = {k: v for k, v in PRESETS["paper"].items() if k != "elitism"}
    monkeypatch.setitem(settings_module.PRESETS, "paper", incomplete)
    with pytest.raises(RuntimeError, match=r"preset 'paper' .* missing \['elitism'\]"):
        settings_module._check_presets()


def test_replacement_names_a_survival_operator() -> None:
    s = GASettings.model_validate({"replacement": {"name": "plus"}})
    assert s.replacement.kind == "survival" and s.replacement.name == "plus"
    assert s.resolved()["replacement"] == "plus"  # written back as the bare name
    assert GASettings().resolved()["replacement"] == "parent"
    with pytest.raises(InputError) as err:
        parse_ga_settings({"replacement": "best"})
    assert err.value.field == "ga.replacement"
    assert "unknown survival operator 'best'" in err.value.message
    assert "generational, nsga2, parent, plus" in err.value.message
