"""``GASettings``: the ``ga:`` section of a problem file, with presets and operator settings.

The presets (:mod:`jerkplan.ga.presets`) are the only source of defaults: every field's
default is read from ``PRESETS["default"]``, and the preset validator fills whatever a
problem file leaves out from the chosen preset, so ``GASettings()`` and ``{}`` give the
default preset. ``replacement`` names a survival operator (registry kind ``survival``:
``generational``, ``plus``, ``parent`` built in, or a plug-in), given as a name or as
``{name: ..., <settings>}``; it is written back as the bare name when it has no settings.

Validation happens here, once. Operator settings are checked against the named operator's
own settings model inside the field validators, and pydantic keeps the nested location, so a
bad value is reported at its dotted path, e.g. ``loc == ("crossover", "eta")`` (the problem
loader prefixes ``ga``). An operator that does not accept the chosen encoding is reported at
the operator's field (``("crossover",)``). :func:`parse_ga_settings` turns any of these into
an :class:`~jerkplan.errors.InputError` with ``field="ga.crossover.eta"`` for callers that
do not handle pydantic errors themselves.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_serializer,
    field_validator,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from jerkplan.errors import InputError
from jerkplan.ga import registry
from jerkplan.ga.encoding import MAX_BITS, EncodingName
from jerkplan.ga.operators.base import Operator, OperatorKind, OperatorSettings
from jerkplan.ga.presets import PRESETS, PresetName

_OPERATOR_FIELDS: dict[str, OperatorKind] = {
    "selection": "selection",
    "crossover": "crossover",
    "mutation": "mutation",
    "inversion": "inversion",
    "replacement": "survival",
}
_DEFAULT = PRESETS["default"]


@dataclass(frozen=True)
class OperatorChoice:
    """A named operator with its validated settings."""

    kind: OperatorKind
    name: str
    settings: OperatorSettings

    @property
    def operator(self) -> Operator[Any]:
        """The registered operator object."""
        return registry.get(self.kind, self.name)

    def as_dict(self) -> dict[str, Any]:
        """``{"name": ..., <settings>}``, the form a problem file uses."""
        return {"name": self.name, **self.settings.model_dump(mode="json")}

    def as_value(self) -> str | dict[str, Any]:
        """The bare name when there are no settings, else :meth:`as_dict`."""
        values = self.settings.model_dump(mode="json")
        return {"name": self.name, **values} if values else self.name


def _preset_choice(kind: OperatorKind) -> OperatorChoice:
    """The default preset's operator of this kind (the field default)."""
    field = next(f for f, k in _OPERATOR_FIELDS.items() if k == kind)
    values = _as_mapping(_DEFAULT[field]) or {}
    name = values.pop("name")
    return OperatorChoice(kind, name, registry.get(kind, name).settings(values))


def _as_mapping(value: Any) -> dict[str, Any] | None:
    """A user's operator entry as a dict: a name string becomes {"name": ...}."""
    if value is None:
        return {"name": "none"}
    if isinstance(value, str):
        return {"name": value}
    if isinstance(value, OperatorChoice):
        return value.as_dict()
    if isinstance(value, dict):
        return dict(value)
    return None


def _merge_preset(data: dict[str, Any]) -> dict[str, Any]:
    """Fill what ``data`` leaves out from its preset; operator settings merge if names agree."""
    preset_name = data.get("preset", "default")
    preset = PRESETS.get(preset_name) if isinstance(preset_name, str) else None
    if preset is None:
        return data  # the preset field's own validation reports the bad name
    merged: dict[str, Any] = {**preset, **data}
    for key in _OPERATOR_FIELDS:
        if key not in data:
            continue
        user = _as_mapping(data[key])
        if user is None:
            continue  # the field validator reports the bad type
        base = _as_mapping(preset[key]) or {}
        name = user.get("name", base["name"])
        merged[key] = (
            {**base, **user, "name": name} if name == base["name"] else {**user, "name": name}
        )
    return merged


class GASettings(BaseModel):
    """The GA configuration (the ``ga:`` section of a problem file).

    Every field left out is taken from ``preset``; operator entries are ``{name: ..., <settings>}``
    or just a name. Budget in fitness evaluations: ``population + (generations - 1) * offspring``
    with ``offspring = max(1, round(generation_gap * population))``.
    """

    model_config = ConfigDict(
        extra="forbid", frozen=True, arbitrary_types_allowed=True, allow_inf_nan=False
    )

    preset: PresetName = Field(
        "default", description="configuration that fills the fields left out"
    )
    seed: int = Field(
        _DEFAULT["seed"],
        ge=0,
        le=2**63 - 1,
        description="seed of the one random generator of a run (0 to 2^63 - 1)",
    )
    population: int = Field(
        _DEFAULT["population"], ge=2, le=1_000_000, description="individuals per generation"
    )
    generations: int = Field(
        _DEFAULT["generations"],
        ge=1,
        le=10_000_000,
        description="generations, the initial population counting as 1",
    )
    encoding: EncodingName = Field(_DEFAULT["encoding"], description="genome encoding")
    bits: int = Field(
        _DEFAULT["bits"], ge=1, le=MAX_BITS, description="bits per parameter (binary, gray)"
    )
    selection: OperatorChoice = Field(
        _preset_choice("selection"),
        description="selection operator",
    )
    crossover: OperatorChoice = Field(
        _preset_choice("crossover"),
        description="crossover operator",
    )
    mutation: OperatorChoice = Field(
        _preset_choice("mutation"),
        description="mutation operator",
    )
    inversion: OperatorChoice = Field(
        _preset_choice("inversion"),
        description="inversion operator",
    )
    elitism: int = Field(
        _DEFAULT["elitism"],
        ge=0,
        description="best individuals always kept (generational replacement)",
    )
    generation_gap: float = Field(
        _DEFAULT["generation_gap"],
        gt=0.0,
        le=1.0,
        description="fraction of the population produced as offspring per generation",
    )
    replacement: OperatorChoice = Field(
        _preset_choice("survival"),
        description=(
            "survival operator; built in: generational (offspring replace the worst), plus "
            "(best of parents + offspring), parent (each child replaces its own parent "
            "unless worse)"
        ),
    )
    stall_generations: int | None = Field(
        _DEFAULT["stall_generations"],
        ge=1,
        description="stop after this many generations without improvement of the best",
    )
    stall_evaluations: int | None = Field(
        _DEFAULT["stall_evaluations"],
        ge=1,
        description=(
            "stop after this many evaluations without improvement of the best (with "
            "stall_generations, whichever comes first); a window that does not depend on "
            "how many offspring a generation has"
        ),
    )
    stall_tolerance: float = Field(
        _DEFAULT["stall_tolerance"],
        ge=0.0,
        le=1.0,
        description="relative improvement below which a generation counts as stalled",
    )
    target: float | None = Field(
        _DEFAULT["target"], description="stop once a feasible objective <= target is found"
    )
    target_gap: float | None = Field(
        _DEFAULT["target_gap"],
        ge=0.0,
        description=(
            "stop (solve) once a feasible objective within this relative gap of the certified "
            "lower bound is found: objective <= bound * (1 + target_gap)"
        ),
    )
    eliminate_duplicates: bool = Field(
        _DEFAULT["eliminate_duplicates"],
        description=(
            "breed again in place of children equal to a population member or an earlier "
            "child, so no evaluation is spent on a repeated genome (stateless variation only)"
        ),
    )
    constraint_handling: Literal["deb", "penalty"] = Field(
        _DEFAULT["constraint_handling"],
        description="deb: feasibility rules; penalty: objective + penalty_weight * total violation",
    )
    penalty_weight: float = Field(
        _DEFAULT["penalty_weight"], gt=0.0, description="weight of the static penalty"
    )

    @model_validator(mode="before")
    @classmethod
    def _fill_from_preset(cls, data: Any) -> Any:
        if data is None:
            return dict(PRESETS["default"])
        if isinstance(data, dict):
            return _merge_preset(data)
        return data

    @field_validator(
        "selection", "crossover", "mutation", "inversion", "replacement", mode="before"
    )
    @classmethod
    def _operator(cls, value: Any, info: ValidationInfo) -> OperatorChoice:
        assert info.field_name is not None
        kind = _OPERATOR_FIELDS[info.field_name]
        mapping = _as_mapping(value)
        if mapping is None:
            raise PydanticCustomError(
                "jerkplan_operator_type",
                "expected an operator name or a mapping with 'name', found {found}",
                {"found": type(value).__name__},
            )
        name = mapping.pop("name", None)
        if not isinstance(name, str):
            raise PydanticCustomError(
                "jerkplan_operator_name",
                "expected 'name' of a {kind} operator (a string), found {found}",
                {"kind": kind, "found": repr(name)},
            )
        try:
            operator = registry.get(kind, name)
        except KeyError as err:
            # a ValueError: reported as its message alone, without the (merged) input
            raise ValueError(err.args[0]) from None
        return OperatorChoice(kind, name, operator.settings(mapping))

    @model_validator(mode="after")
    def _cross_checks(self) -> GASettings:
        errors: list[InitErrorDetails] = []
        for key in _OPERATOR_FIELDS:
            choice: OperatorChoice = getattr(self, key)
            accepted = choice.operator.encodings
            if self.encoding not in accepted:
                errors.append(
                    InitErrorDetails(
                        type=PydanticCustomError(
                            "jerkplan_operator_encoding",
                            "{kind} operator '{name}' accepts encodings {accepted}, "
                            "found encoding '{found}'",
                            {
                                "kind": key,
                                "name": choice.name,
                                "accepted": ", ".join(sorted(accepted)),
                                "found": self.encoding,
                            },
                        ),
                        loc=(key,),
                        input=choice.name,
                    )
                )
        stateful = [
            key
            for key in ("crossover", "mutation", "inversion")
            if getattr(self, key).operator.stateful
        ]
        if self.eliminate_duplicates and stateful:
            errors.append(
                InitErrorDetails(
                    type=PydanticCustomError(
                        "jerkplan_duplicates",
                        "eliminate_duplicates breeds again, which a stateful {kind} operator "
                        "('{name}') does not allow; use false",
                        {"kind": stateful[0], "name": getattr(self, stateful[0]).name},
                    ),
                    loc=("eliminate_duplicates",),
                    input=True,
                )
            )
        if self.elitism >= self.population:
            errors.append(
                InitErrorDetails(
                    type=PydanticCustomError(
                        "jerkplan_elitism",
                        "elitism should be less than population ({population}), found {elitism}",
                        {"population": self.population, "elitism": self.elitism},
                    ),
                    loc=("elitism",),
                    input=self.elitism,
                )
            )
        if errors:
            raise ValidationError.from_exception_data(type(self).__name__, errors)
        return self

    @field_serializer("selection", "crossover", "mutation", "inversion")
    def _serialize_operator(self, choice: OperatorChoice) -> dict[str, Any]:
        return choice.as_dict()

    @field_serializer("replacement")
    def _serialize_survival(self, choice: OperatorChoice) -> str | dict[str, Any]:
        return choice.as_value()

    @property
    def offspring(self) -> int:
        """Offspring evaluated per generation after the first."""
        return max(1, round(self.generation_gap * self.population))

    @property
    def budget(self) -> int:
        """Fitness evaluations of a run that reaches ``generations``."""
        return self.population + (self.generations - 1) * self.offspring

    def resolved(self) -> dict[str, Any]:
        """Every setting after the preset is applied, JSON-ready (`validate`, result.json)."""
        return self.model_dump(mode="json")


def _check_presets() -> None:
    """Every preset sets every field (the presets are the only source of defaults)."""
    fields = set(GASettings.model_fields) - {"preset"}
    for name, values in PRESETS.items():
        if set(values) != fields:
            raise RuntimeError(
                f"preset '{name}' must set exactly the GASettings fields; "
                f"missing {sorted(fields - set(values))}, unknown {sorted(set(values) - fields)}"
            )


_check_presets()


def parse_ga_settings(data: Any, *, prefix: str = "ga", file: str | None = None) -> GASettings:
    """Validate a ``ga:`` mapping; the first error becomes an InputError at its dotted path.

    E.g. ``{"crossover": {"name": "sbx", "eta": -1}}`` raises
    ``InputError(field="ga.crossover.eta", "Input should be greater than 0, found -1")``.
    """
    try:
        return GASettings.model_validate({} if data is None else data)
    except ValidationError as err:
        first = err.errors()[0]
        path = ".".join([prefix, *(str(p) for p in first["loc"])])
        cause = (first.get("ctx") or {}).get("error")
        if first["type"] == "value_error" and cause is not None:
            raise InputError(str(cause), file=file, field=path) from None
        found = first.get("input")
        custom = str(first["type"]).startswith("jerkplan_") or isinstance(found, dict)
        shown = "" if custom else f", found {found!r}"
        raise InputError(f"{first['msg']}{shown}", file=file, field=path) from None
