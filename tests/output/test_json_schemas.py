"""``jerkplan schema problem|result``: JSON Schemas from the pydantic models that real files
(configs/*.yaml, results of the real writer, a version-0 result) validate against, and that
list the installed GA operators, plug-ins included.

The ``jsonschema`` package is used when installed; the small validator below (the subset of
draft 2020-12 the schemas use, refusing any keyword it does not know) runs always.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from numpy.typing import NDArray
from pydantic import Field
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.ga import registry
from jerkplan.ga.operators.base import (
    OPERATOR_KINDS,
    REAL_ENCODING,
    Context,
    CrossoverOperator,
    OperatorSettings,
)
from jerkplan.output.json_schemas import DIALECT, problem_schema, result_schema
from jerkplan.output.result_schema import SCHEMA_VERSION, ResultFile
from jerkplan.problem.schema import ProblemFile
from tests.support.plot_data import ROOT, V0, evaluated, solved

Schema = dict[str, Any]

#: Keywords that only annotate (ignored by validation).
ANNOTATIONS = {"$schema", "$defs", "title", "description", "default", "examples"}
_TYPES: dict[str, Any] = {
    "object": dict,
    "array": list,
    "string": str,
    "boolean": bool,
    "null": type(None),
}


def _is_type(value: object, name: str) -> bool:
    if name in ("number", "integer"):
        if isinstance(value, bool) or not isinstance(value, int | float):
            return False
        return name == "number" or float(value).is_integer()
    return isinstance(value, _TYPES[name])


def errors(schema: Schema | bool, value: object, root: Schema, where: str = "") -> list[str]:
    """Where ``value`` breaks ``schema`` (empty when it validates); unknown keywords fail."""
    if schema is True:
        return []
    if schema is False:
        return [f"{where}: nothing is allowed here"]
    out: list[str] = []
    for key, rule in schema.items():
        if key in ANNOTATIONS or key.startswith("x-"):
            continue
        if key == "$ref":
            assert rule.startswith("#/$defs/"), rule
            out += errors(root["$defs"][rule.removeprefix("#/$defs/")], value, root, where)
        elif key == "type":
            names = rule if isinstance(rule, list) else [rule]
            if not any(_is_type(value, n) for n in names):
                out.append(f"{where}: not of type {rule}")
        elif key == "enum":
            if value not in rule:
                out.append(f"{where}: {value!r} not in {rule}")
        elif key == "const":
            if value != rule:
                out.append(f"{where}: {value!r} is not {rule!r}")
        elif key == "anyOf":
            if all(errors(sub, value, root, where) for sub in rule):
                out.append(f"{where}: matches none of anyOf")
        elif key == "oneOf":
            if sum(not errors(sub, value, root, where) for sub in rule) != 1:
                out.append(f"{where}: does not match exactly one of oneOf")
        elif key == "allOf":
            for sub in rule:
                out += errors(sub, value, root, where)
        elif key == "not":
            if not errors(rule, value, root, where):
                out.append(f"{where}: matches a 'not'")
        elif key in ("properties", "required", "additionalProperties", "propertyNames"):
            if isinstance(value, dict):
                out += _object(key, rule, schema, value, root, where)
        elif key in ("items", "prefixItems", "minItems", "maxItems"):
            if isinstance(value, list):
                out += _array(key, rule, schema, value, root, where)
        elif key in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
            if _is_type(value, "number"):
                ok = {
                    "minimum": value >= rule,
                    "maximum": value <= rule,
                    "exclusiveMinimum": value > rule,
                    "exclusiveMaximum": value < rule,
                }
                if not ok[key]:
                    out.append(f"{where}: {value} breaks {key} {rule}")
        elif key in ("minLength", "maxLength"):
            if isinstance(value, str) and not (
                len(value) >= rule if key == "minLength" else len(value) <= rule
            ):
                out.append(f"{where}: length breaks {key} {rule}")
        else:
            raise AssertionError(f"{where}: keyword {key!r} is not JSON Schema (or not known)")
    return out


def _object(
    key: str, rule: Any, schema: Schema, value: dict[str, Any], root: Schema, where: str
) -> list[str]:
    out: list[str] = []
    if key == "properties":
        for name, sub in rule.items():
            if name in value:
                out += errors(sub, value[name], root, f"{where}.{name}")
    elif key == "required":
        out += [f"{where}: missing {name}" for name in rule if name not in value]
    elif key == "additionalProperties":
        known = schema.get("properties", {})
        for name, item in value.items():
            if name not in known:
                out += errors(rule, item, root, f"{where}.{name}")
    else:
        for name in value:
            out += errors(rule, name, root, f"{where}.<{name}>")
    return out


def _array(
    key: str, rule: Any, schema: Schema, value: list[Any], root: Schema, where: str
) -> list[str]:
    if key == "minItems":
        return [] if len(value) >= rule else [f"{where}: fewer than {rule} items"]
    if key == "maxItems":
        return [] if len(value) <= rule else [f"{where}: more than {rule} items"]
    if key == "prefixItems":
        return [e for i, s in enumerate(rule[: len(value)]) for e in errors(s, value[i], root)]
    start = len(schema.get("prefixItems", []))
    return [e for i, v in enumerate(value[start:]) for e in errors(rule, v, root, f"{where}[{i}]")]


def validate(schema: Schema, value: object) -> list[str]:
    """Errors of ``value`` under ``schema``: the small validator, and jsonschema if installed."""
    found = errors(schema, value, schema)
    try:
        import jsonschema  # type: ignore[import-untyped]
    except ImportError:
        return found
    validator = jsonschema.Draft202012Validator(schema)
    jsonschema.Draft202012Validator.check_schema(schema)
    assert (not found) == validator.is_valid(value), (found, list(validator.iter_errors(value)))
    return found


def _schema_from_cli(name: str) -> Schema:
    run = CliRunner().invoke(app, ["schema", name])
    assert run.exit_code == 0, run.output
    parsed: Schema = json.loads(run.stdout)
    return parsed


PROBLEM_FILES = sorted(p for p in (ROOT / "configs").glob("*.yaml") if p.name != "paper-knots.yaml")


def test_schema_command_prints_both_schemas_as_json() -> None:
    result = _schema_from_cli("result")
    problem = _schema_from_cli("problem")

    assert result["$schema"] == problem["$schema"] == DIALECT
    assert result["x-jerkplan-schema-version"] == SCHEMA_VERSION
    assert result["properties"]["schema_version"]["maximum"] == SCHEMA_VERSION
    assert {"status", "objective", "knots", "limits", "config"} <= set(result["required"])
    assert set(problem["properties"]) == set(ProblemFile.model_fields)
    assert result == result_schema() and problem == problem_schema()


@pytest.mark.slow
def test_real_results_validate_against_the_result_schema(tmp_path: Path) -> None:
    schema = _schema_from_cli("result")
    paths = [solved(tmp_path, "s").json_path, evaluated(tmp_path, "e").json_path]
    paths.append(V0.with_suffix(".json"))

    for path in paths:
        document = json.loads(path.read_text())
        assert validate(schema, document) == [], path.name
        ResultFile.model_validate(document)  # the model agrees


@pytest.mark.slow
def test_result_schema_refuses_what_the_reader_refuses(tmp_path: Path) -> None:
    schema = result_schema()
    good = json.loads(evaluated(tmp_path).json_path.read_text())

    for key, value in (("status", "done"), ("schema_version", SCHEMA_VERSION + 1)):
        assert validate(schema, {**good, key: value}), key
    assert validate(schema, {k: v for k, v in good.items() if k != "limits"})
    broken = json.loads(json.dumps(good))
    broken["limits"]["v"].pop("violated")
    assert validate(schema, broken)


@pytest.mark.parametrize("path", PROBLEM_FILES, ids=[p.name for p in PROBLEM_FILES])
def test_problem_files_validate_against_the_problem_schema(path: Path) -> None:
    schema = problem_schema()
    data = yaml.safe_load(path.read_text())

    assert validate(schema, data) == []
    ProblemFile.model_validate(data)  # the model agrees


@pytest.mark.slow
def test_problem_schema_refuses_unknown_keys_and_operators() -> None:
    schema = problem_schema()
    data = yaml.safe_load((ROOT / "configs" / "planar2dof.yaml").read_text())

    assert validate(schema, {**data, "limit": {}})
    assert validate(schema, {**data, "ga": {"crossover": "no-such-operator"}})
    assert validate(schema, {**data, "ga": {"crossover": {"name": "sbx", "no_such": 1}}})
    assert validate(schema, {**data, "limits": {"v": {"lower": -1, "hi": 1}}})
    # what a person writes: expressions, per-joint lists, names, operator mappings, null ga
    good = {
        **data,
        "limits": {"v": [1.2, "2*pi"], "tau": "none", "q": {"upper": "pi"}},
        "ga": {"crossover": {"name": "sbx", "eta": 20}, "mutation": None, "seed": 4},
    }
    assert validate(schema, good) == []
    ProblemFile.model_validate(good)
    assert validate(schema, {**data, "ga": None}) == []


def test_every_operator_kind_lists_its_installed_operators() -> None:
    ga = problem_schema()["$defs"]["GASettings"]

    assert list(ga["x-operators"]) == list(OPERATOR_KINDS)
    for kind in OPERATOR_KINDS:
        assert ga["x-operators"][kind] == registry.names(kind)
    assert "de" in ga["properties"]["crossover"]["anyOf"][0]["enum"]


class _HalfwaySettings(OperatorSettings):
    weight: float = Field(0.5, ge=0.0, le=1.0, description="weight of the first parent")


def _halfway(
    rng: np.random.Generator, parents: NDArray[Any], ctx: Context, s: _HalfwaySettings
) -> NDArray[Any]:
    a, b = parents[0], parents[1]
    return np.stack([s.weight * a + (1 - s.weight) * b, (1 - s.weight) * a + s.weight * b])


def test_a_plug_in_operator_registered_in_process_appears_in_the_schema() -> None:
    plugin = CrossoverOperator(
        name="halfway-test", settings_model=_HalfwaySettings, encodings=REAL_ENCODING,
        function=_halfway,
    )  # fmt: skip
    registry.register(plugin)
    try:
        schema = _schema_from_cli("problem")
        crossover = schema["$defs"]["GASettings"]["properties"]["crossover"]
        assert "halfway-test" in crossover["anyOf"][0]["enum"]
        assert "halfway-test" in schema["$defs"]["GASettings"]["x-operators"]["crossover"]
        data = yaml.safe_load((ROOT / "configs" / "planar2dof.yaml").read_text())
        data["ga"] = {"crossover": {"name": "halfway-test", "weight": 0.25}}
        assert validate(schema, data) == []
        data["ga"]["crossover"]["weight"] = 2.0
        assert validate(schema, data)  # its settings' ranges come along
    finally:
        registry.unregister("crossover", "halfway-test")
    assert "halfway-test" not in json.dumps(problem_schema())


def test_number_limits_in_the_schema_are_json_schema_keywords() -> None:
    spacecraft = problem_schema()["$defs"]["SpacecraftBlock"]["properties"]["mass"]

    assert spacecraft["exclusiveMinimum"] == 0 and "gt" not in spacecraft
    assert not math.isnan(float(spacecraft["exclusiveMinimum"]))
