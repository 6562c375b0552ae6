"""JSON Schemas of the problem file and of result.json, generated from the pydantic models.

``jerkplan schema problem`` and ``jerkplan schema result`` print them, so that editors and
scripts can validate files. Both are built at run time from the models that validate the
files, so they cannot drift from them:

- the result schema is :class:`~jerkplan.output.result_schema.ResultFile`'s;
- the problem schema is :class:`~jerkplan.problem.schema.ProblemFile`'s, with two additions
  pydantic cannot make on its own: the values written as expressions or per-joint lists
  (``"pi/18"``, ``v: 1.2``, ``q: {lower: ..., upper: ...}``) are described as a person writes
  them rather than as they are stored, and each GA operator field (one per kind of
  :data:`jerkplan.ga.operators.base.OPERATOR_KINDS`) lists the operators installed now,
  plug-ins of the ``jerkplan.operators`` entry-point group included, each with its settings.

A schema accepts every file its model accepts; the models check a few things a schema cannot
(e.g. a robot needs exactly one of ``urdf`` and ``example``), so a file that validates against
the schema can still be refused with a message naming the field.
"""

from __future__ import annotations

import json
import typing
from collections.abc import Callable
from typing import Any, Literal

from pydantic import BaseModel
from pydantic.json_schema import GenerateJsonSchema, JsonSchemaValue
from pydantic_core import core_schema

from jerkplan.output.result_schema import SCHEMA_VERSION, ResultFile

SchemaName = Literal["problem", "result"]
SCHEMA_NAMES: tuple[SchemaName, ...] = ("problem", "result")

DIALECT = "https://json-schema.org/draft/2020-12/schema"
"""The JSON Schema dialect of both schemas (pydantic writes draft 2020-12)."""

_EXPRESSION: JsonSchemaValue = {
    "type": "string",
    "description": 'an arithmetic expression of numbers and pi, e.g. "pi/18" or "-2*pi"',
}
_VALUE_DEFS: dict[str, JsonSchemaValue] = {
    "NumberValue": {
        "description": "a number, or an expression that evaluates to one",
        "anyOf": [{"type": "number"}, _EXPRESSION],
    },
    "PerJointValue": {
        "description": "one value for every joint, or a list with one value per joint",
        "anyOf": [
            {"$ref": "#/$defs/NumberValue"},
            {"type": "array", "minItems": 1, "items": {"$ref": "#/$defs/NumberValue"}},
        ],
    },
    "IntervalValue": {
        "description": "lower and/or upper bounds, each for every joint or per joint",
        "type": "object",
        "properties": {
            "lower": {"anyOf": [{"$ref": "#/$defs/PerJointValue"}, {"type": "null"}]},
            "upper": {"anyOf": [{"$ref": "#/$defs/PerJointValue"}, {"type": "null"}]},
        },
        "additionalProperties": False,
    },
    "BoundValue": {
        "description": "a symmetric magnitude |x| <= value (for every joint or per joint, > 0), "
        "an interval {lower, upper}, or 'none' to lift a limit the URDF would supply",
        "anyOf": [{"$ref": "#/$defs/PerJointValue"}, {"$ref": "#/$defs/IntervalValue"}],
    },
    "Vector3Value": {
        "description": "three numbers",
        "type": "array",
        "minItems": 3,
        "maxItems": 3,
        "items": {"$ref": "#/$defs/NumberValue"},
    },
    "InertiaValue": {
        "description": "principal moments [ixx, iyy, izz] or a symmetric 3x3 matrix [kg m^2]",
        "anyOf": [
            {"$ref": "#/$defs/Vector3Value"},
            {
                "type": "array",
                "minItems": 3,
                "maxItems": 3,
                "items": {"$ref": "#/$defs/Vector3Value"},
            },
        ],
    },
}


def _value_functions() -> dict[Callable[..., Any], str]:
    """The problem file's value validators (by function) -> the definition describing them."""
    from jerkplan.problem import values

    aliases = {
        "NumberValue": values.Number,
        "PerJointValue": values.PerJoint,
        "BoundValue": values.Bound,
        "IntervalValue": values.IntervalField,
        "Vector3Value": values.Vector3,
        "InertiaValue": values.Inertia,
        "DurationsValue": values.Durations,
    }
    out: dict[Callable[..., Any], str] = {}
    for name, alias in aliases.items():
        for meta in typing.get_args(alias)[1:]:
            func = getattr(meta, "func", None)
            if callable(func):
                out[func] = "PerJointValue" if name == "DurationsValue" else name
    return out


class _ProblemSchemaGenerator(GenerateJsonSchema):
    """Describes the problem file's flexible values as they are written."""

    def function_before_schema(
        self, schema: core_schema.BeforeValidatorFunctionSchema
    ) -> JsonSchemaValue:
        function = schema["function"].get("function")
        name = _value_functions().get(function) if callable(function) else None
        if name is not None:
            return {_PLACEHOLDER: name}  # pydantic resolves its own $refs: ours come later
        return super().function_before_schema(schema)


_PLACEHOLDER = "x-jerkplan-value"
#: pydantic's names of numeric constraints it cannot place itself -> JSON Schema keywords
#: (they apply to numbers only, so an expression string still validates).
_CONSTRAINTS = {
    "gt": "exclusiveMinimum",
    "ge": "minimum",
    "lt": "exclusiveMaximum",
    "le": "maximum",
}


def _resolve_placeholders(value: object) -> object:
    """Each ``{x-jerkplan-value: name, ...}`` becomes ``{$ref: #/$defs/name, ...}``."""
    if isinstance(value, dict):
        out = {key: _resolve_placeholders(item) for key, item in value.items()}
        name = out.pop(_PLACEHOLDER, None)
        if isinstance(name, str):
            for short, keyword in _CONSTRAINTS.items():
                if short in out:
                    out[keyword] = out.pop(short)
            out = {"$ref": f"#/$defs/{name}", **out}
        return out
    if isinstance(value, list):
        return [_resolve_placeholders(item) for item in value]
    return value


def _references(value: object) -> set[str]:
    """Names of the ``#/$defs/<name>`` a schema fragment refers to."""
    found: set[str] = set()
    if isinstance(value, dict):
        ref = value.get("$ref")
        if isinstance(ref, str) and ref.startswith("#/$defs/"):
            found.add(ref.removeprefix("#/$defs/"))
        for item in value.values():
            found |= _references(item)
    elif isinstance(value, list):
        for item in value:
            found |= _references(item)
    return found


def _prune(schema: dict[str, Any]) -> None:
    """Drop the definitions nothing refers to (directly or through other definitions)."""
    defs: dict[str, Any] = schema.get("$defs", {})
    root = {k: v for k, v in schema.items() if k != "$defs"}
    keep: set[str] = set()
    todo = _references(root)
    while todo:
        name = todo.pop()
        if name in keep or name not in defs:
            continue
        keep.add(name)
        todo |= _references(defs[name])
    schema["$defs"] = {name: defs[name] for name in sorted(keep)}


def operator_schema(kind: str, defs: dict[str, Any]) -> JsonSchemaValue:
    """The schema of one operator field: a name, or ``{name: ..., <settings>}``.

    Lists every operator of ``kind`` installed now (built-in and plug-in); settings models'
    own definitions are added to ``defs``.
    """
    from jerkplan.ga import registry

    names = registry.names(kind)  # type: ignore[arg-type]  # a kind from OPERATOR_KINDS
    variants: list[JsonSchemaValue] = [
        {"type": "string", "enum": names, "description": "an operator, default settings"}
    ]
    if "none" in names:
        variants.append({"type": "null", "description": "the same as 'none'"})
    for name in names:
        operator = registry.get(kind, name)  # type: ignore[arg-type]
        settings = operator.settings_model.model_json_schema()
        defs.update(settings.pop("$defs", {}))
        variants.append(
            {
                "type": "object",
                "title": f"{kind} '{name}'",
                "description": str(getattr(operator, "description", "") or settings.get("title")),
                "properties": {"name": {"const": name}, **settings.get("properties", {})},
                "required": ["name"],
                "additionalProperties": False,
                "x-encodings": sorted(operator.encodings),
            }
        )
    variants.append(
        {
            "type": "object",
            "description": "settings of the preset's operator of this kind (no 'name')",
            "not": {"required": ["name"]},
        }
    )
    return {
        "description": f"a {kind} operator name, or a mapping with 'name' and its settings; "
        f"installed: {', '.join(names)}",
        "anyOf": variants,
    }


def _operator_fields(model: type[BaseModel]) -> dict[str, str]:
    """Operator kind -> the field of ``model`` that names an operator of that kind.

    A field is an operator field when its default is an operator choice (it has a ``kind``
    of :data:`~jerkplan.ga.operators.base.OPERATOR_KINDS`); field names need not be kinds
    (``replacement`` names a ``survival`` operator).
    """
    from jerkplan.ga.operators.base import OPERATOR_KINDS

    out: dict[str, str] = {}
    for name, field in model.model_fields.items():
        default = field.get_default(call_default_factory=True, validated_data={})
        kind = getattr(default, "kind", None)
        if kind in OPERATOR_KINDS and hasattr(default, "name"):
            out[str(kind)] = name
    return {kind: out[kind] for kind in OPERATOR_KINDS if kind in out}


def problem_schema() -> dict[str, Any]:
    """The JSON Schema of a problem file (YAML parsed to JSON data)."""
    from jerkplan.ga import registry
    from jerkplan.ga.operators.base import OPERATOR_KINDS
    from jerkplan.ga.settings import GASettings
    from jerkplan.problem.schema import ProblemFile

    generated = ProblemFile.model_json_schema(
        mode="validation", schema_generator=_ProblemSchemaGenerator
    )
    schema = typing.cast(dict[str, Any], _resolve_placeholders(generated))
    defs: dict[str, Any] = schema.setdefault("$defs", {})
    defs.update(_VALUE_DEFS)
    ga = defs["GASettings"]
    defaults = GASettings().model_dump(mode="json")
    operators: dict[str, list[str]] = {}
    for kind, field_name in _operator_fields(GASettings).items():
        field = GASettings.model_fields[field_name]
        entry = operator_schema(kind, defs)
        entry["default"] = defaults.get(field_name)
        if field.description:
            entry["description"] = f"{field.description}; {entry['description']}"
        ga["properties"][field_name] = entry
    for kind in OPERATOR_KINDS:
        operators[kind] = registry.names(kind)
    ga["x-operators"] = operators
    schema["properties"]["ga"] = {"anyOf": [{"$ref": "#/$defs/GASettings"}, {"type": "null"}]}
    _prune(schema)
    return {"$schema": DIALECT, **schema}


def result_schema() -> dict[str, Any]:
    """The JSON Schema of result.json (``schema_version`` up to :data:`SCHEMA_VERSION`)."""
    schema = ResultFile.model_json_schema(mode="validation")
    schema.setdefault("x-jerkplan-schema-version", SCHEMA_VERSION)
    return {"$schema": DIALECT, **schema}


def json_schema(name: SchemaName) -> dict[str, Any]:
    """The schema called ``name`` (``problem`` or ``result``)."""
    return problem_schema() if name == "problem" else result_schema()


def schema_text(name: SchemaName) -> str:
    """The schema as indented JSON text with a final newline."""
    return json.dumps(json_schema(name), indent=2, allow_nan=False) + "\n"
