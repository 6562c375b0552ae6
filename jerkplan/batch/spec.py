"""The sweep file: a base problem, fixed overrides, axes of overrides, and solve options.

Example (paths relative to the sweep file)::

    problem: ../configs/planar2dof.yaml
    set:                          # applied to every run, as --set
      ga.generations: 40
    grid:                         # every combination of these axes
      task.knots: 1..3            # integers 1, 2, 3 (both ends included)
      ga.seed: [1, 2]             # any YAML values, "pi/4" expressions included
    zip:                          # these axes move together (same length); a list of such
      task.durations: {linspace: [4, 8, 3]}   # 4.0, 6.0, 8.0 (start, stop, count)
      limits.tau: [2.5, 3.0, 3.5]
    solve: {polish: false}        # keyword options of jerkplan.api.solve

Runs are the product of the dimensions, in file order: each grid axis, then each zip group,
the last one varying fastest. A run's overrides are ``set`` first, then its axis values.
"""

from __future__ import annotations

import inspect
import itertools
import re
import typing
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import ConfigDict, ValidationError, create_model

from jerkplan.batch.artifacts import MAX_RUNS
from jerkplan.batch.naming import run_names
from jerkplan.errors import InputError
from jerkplan.problem.expressions import ExpressionError, parse_number
from jerkplan.problem.overrides import Override, override_from_value
from jerkplan.problem.schema_errors import format_field
from jerkplan.problem.yaml_source import FieldPath, YamlDocument, read_yaml_mapping

MAX_AXIS_VALUES = 10_000
"""Most values one axis may take."""

MAX_AXES = 32
"""Most axes a sweep may have (grid axes and zipped axes together)."""

MAX_RANGE_DIGITS = 15
"""Most digits of an end of an integer range ``A..B``."""

_KEYS = ("problem", "set", "grid", "zip", "solve")
_NOT_SOLVE_OPTIONS = ("problem", "on_generation", "seed", "generations", "population")
"""api.solve parameters a sweep's ``solve:`` block does not take: the problem is the run's,
and ``ga.seed``, ``ga.generations``, ``ga.population`` are overrides like any other."""
_RANGE = re.compile(r"\s*(-?[0-9]+)\s*\.\.\s*(-?[0-9]+)\s*")


@dataclass(frozen=True)
class Dimension:
    """One factor of the product: a grid axis (one path) or a zip group (several paths).

    Attributes:
        kind: ``grid`` or ``zip``.
        paths: the overridden field paths.
        values: one tuple per step, one value per path.
    """

    kind: str
    paths: tuple[FieldPath, ...]
    values: tuple[tuple[Any, ...], ...]


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep before validation.

    Attributes:
        index: 0-based position in the sweep's product order.
        name: its folder name (`jerkplan.batch.naming`).
        overrides: the fixed overrides, then the axis values, as overrides.
        axis_values: canonical axis PATH -> this run's value, in axis order.
    """

    index: int
    name: str
    overrides: tuple[Override, ...]
    axis_values: dict[str, Any]


@dataclass(frozen=True)
class SweepSpec:
    """A sweep file, understood.

    Attributes:
        path: the sweep file.
        problem: the base problem file, resolved.
        fixed: the ``set`` overrides.
        dimensions: the grid axes then the zip groups.
        solve: keyword options for `jerkplan.api.solve`, every one given a value.
    """

    path: Path
    problem: Path
    fixed: tuple[Override, ...]
    dimensions: tuple[Dimension, ...]
    solve: dict[str, Any]

    @property
    def axis_paths(self) -> tuple[FieldPath, ...]:
        return tuple(path for dimension in self.dimensions for path in dimension.paths)

    @property
    def axis_keys(self) -> tuple[str, ...]:
        """The canonical axis PATHs, the axis columns of runs.csv."""
        return tuple(format_field(path) for path in self.axis_paths)

    def runs(self) -> list[RunSpec]:
        """Every run, in product order (the last dimension varies fastest)."""
        combos = list(itertools.product(*(dimension.values for dimension in self.dimensions)))
        assignments: list[dict[FieldPath, Any]] = []
        for combo in combos:
            values: dict[FieldPath, Any] = {}
            for dimension, step in zip(self.dimensions, combo, strict=True):
                values.update(zip(dimension.paths, step, strict=True))
            assignments.append(values)
        names = run_names(self.axis_paths, assignments)
        where = f"{self.path}"
        runs = []
        for index, (values, name) in enumerate(zip(assignments, names, strict=True)):
            axis = tuple(
                override_from_value(format_field(path), value, where=where)
                for path, value in values.items()
            )
            runs.append(
                RunSpec(
                    index=index,
                    name=name,
                    overrides=(*self.fixed, *axis),
                    axis_values={override.key: override.value for override in axis},
                )
            )
        return runs


class _Reader:
    """Located errors while reading the sweep document."""

    def __init__(self, document: YamlDocument) -> None:
        self.document = document

    def error(self, location: FieldPath, message: str, field: str | None = None) -> InputError:
        return InputError(
            message,
            file=self.document.path,
            line=self.document.line_of(location),
            field=field if field is not None else format_field(location),
        )

    def mapping(self, location: FieldPath, value: Any) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.error(location, f"expected a mapping of PATH: VALUES, found {shown(value)}")
        return value

    def override(self, location: FieldPath, path_text: str, value: Any) -> Override:
        where = format_field(location)
        try:
            return override_from_value(path_text, value, where=where)
        except InputError as exc:
            raise self.error(location, exc.message, field=f"{where}[{path_text!r}]") from None

    def axis_size(self, location: FieldPath, path_text: str, raw: Any) -> int:
        """How many values the axis ``raw`` takes, read from its spec without expanding it.

        Raises:
            InputError: not a list, a range or a linspace; an empty list or range; a range
                end of more than `MAX_RANGE_DIGITS` digits; more than `MAX_AXIS_VALUES`.
        """
        field = _axis_field(location, path_text)
        if isinstance(raw, list):
            if not raw:
                raise self.error(location, "an axis needs at least one value", field)
            size = len(raw)
        elif isinstance(raw, str) and (match := _RANGE.fullmatch(raw)):
            ends = match.group(1), match.group(2)
            if any(len(end.lstrip("-")) > MAX_RANGE_DIGITS for end in ends):
                raise self.error(
                    location, f"a range end has more than {MAX_RANGE_DIGITS} digits", field
                )
            first, last = int(ends[0]), int(ends[1])
            if first > last:
                raise self.error(location, f"empty range {raw!r}: {first} > {last}", field)
            size = last - first + 1
        elif isinstance(raw, dict) and list(raw) == ["linspace"]:
            size = self.linspace_count(location, field, raw["linspace"])
        else:
            raise self.error(
                location,
                "expected a list of values, an integer range such as 1..10, or "
                f"{{linspace: [start, stop, count]}}, found {shown(raw)}",
                field,
            )
        if size > MAX_AXIS_VALUES:
            raise self.error(location, f"{size} values: more than {MAX_AXIS_VALUES}", field)
        return size

    def axis_values(self, location: FieldPath, path_text: str, raw: Any) -> list[Any]:
        """The values of an axis whose size `axis_size` has checked."""
        self.axis_size(location, path_text, raw)
        if isinstance(raw, list):
            values = raw
        elif isinstance(raw, str):
            match = _RANGE.fullmatch(raw)
            assert match is not None
            values = list(range(int(match.group(1)), int(match.group(2)) + 1))
        else:
            values = self.linspace(location, _axis_field(location, path_text), raw["linspace"])
        for value in values:
            self.override(location, path_text, value)  # the values must be plain
        return values

    def linspace_count(self, location: FieldPath, field: str, spec: Any) -> int:
        usage = "linspace takes [start, stop, count]: count >= 2 evenly spaced numbers"
        if not isinstance(spec, list) or len(spec) != 3:
            raise self.error(location, f"{usage}, found {shown(spec)}", field)
        count = spec[2]
        if isinstance(count, bool) or not isinstance(count, int) or count < 2:
            raise self.error(location, f"{usage}; count must be an integer >= 2", field)
        return count

    def linspace(self, location: FieldPath, field: str, spec: Any) -> list[float]:
        usage = "linspace takes [start, stop, count]: count >= 2 evenly spaced numbers"
        count = self.linspace_count(location, field, spec)
        try:
            start, stop = parse_number(spec[0]), parse_number(spec[1])
        except ExpressionError as exc:
            raise self.error(location, f"{usage}: {exc}", field) from None
        # rounded to 12 significant digits: 0.1 steps stay 0.3, not 0.30000000000000004
        return [float(f"{start + (stop - start) * k / (count - 1):.12g}") for k in range(count)]


def _axis_field(location: FieldPath, path_text: str) -> str:
    return f"{format_field(location[:-1])}[{path_text!r}]"


def shown(value: Any, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters: an error line stays one short line."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[: limit - 5]} ...{text[-1]}"


def _solve_options(reader: _Reader, raw: Any) -> dict[str, Any]:
    """The ``solve:`` block checked against `jerkplan.api.solve`'s own keyword options."""
    from jerkplan import api

    hints = typing.get_type_hints(api.solve)
    fields: dict[str, Any] = {}
    for name, parameter in inspect.signature(api.solve).parameters.items():
        if name in _NOT_SOLVE_OPTIONS or parameter.kind is not parameter.KEYWORD_ONLY:
            continue
        fields[name] = (hints[name], parameter.default)
    model = create_model(
        "SolveOptions", __config__=ConfigDict(extra="forbid", strict=True), **fields
    )
    data = reader.mapping(("solve",), raw)
    try:
        options = model.model_validate(data)
    except ValidationError as exc:
        first = exc.errors(include_url=False)[0]
        location: FieldPath = ("solve", *first["loc"])
        message = str(first["msg"])
        if first["loc"] and first["loc"][0] in _NOT_SOLVE_OPTIONS:
            message = "set it as an override (set: or an axis), e.g. ga.seed"
        elif first["type"] == "extra_forbidden":
            message = f"unknown solve option; expected one of: {', '.join(sorted(fields))}"
        raise reader.error(location, message) from None
    return dict(options.model_dump())


def _check_distinct(reader: _Reader, named: Sequence[tuple[FieldPath, Override]]) -> None:
    for i, (location, later) in enumerate(named):
        for _, earlier in named[:i]:
            shorter = min(len(earlier.path), len(later.path))
            if earlier.path[:shorter] == later.path[:shorter]:
                raise reader.error(
                    location,
                    f"{later.key} is also set by {earlier.key}: each field may be set once, "
                    "in set, grid or zip",
                )


def _zip_groups(reader: _Reader, zipped: Any) -> list[tuple[FieldPath, Any]]:
    """The zip groups with their locations: one mapping, or a list of mappings."""
    if isinstance(zipped, dict):
        return [(("zip",), zipped)]
    if isinstance(zipped, list):
        return [(("zip", i), group) for i, group in enumerate(zipped)]
    raise reader.error(("zip",), f"expected a mapping or a list of mappings, found {shown(zipped)}")


def _count_runs(reader: _Reader, grid: Any, groups: list[tuple[FieldPath, Any]]) -> int:
    """The number of runs, from the axes' specs before any is expanded.

    Raises:
        InputError: more than `MAX_AXES` axes, zipped axes of different sizes, or more than
            `MAX_RUNS` runs (refused as soon as the product passes it).
    """
    count, axes = 1, 0
    sections = [(("grid",), grid, False), *((loc, group, True) for loc, group in groups)]
    for location, block, zipped in sections:
        sizes: list[tuple[str, int]] = []
        for path_text, raw in reader.mapping(location, block).items():
            axes += 1
            here: FieldPath = (*location, path_text)
            if axes > MAX_AXES:
                raise reader.error(
                    here, f"more than {MAX_AXES} axes", _axis_field(here, str(path_text))
                )
            size = reader.axis_size(here, str(path_text), raw)
            if zipped and sizes and size != sizes[0][1]:
                raise reader.error(
                    here,
                    f"zipped axes move together and need as many values each: "
                    f"{size} here, {sizes[0][1]} for {sizes[0][0]}",
                    _axis_field(here, str(path_text)),
                )
            sizes.append((str(path_text), size))
            if not zipped or len(sizes) == 1:
                count *= size
            if count > MAX_RUNS:
                raise reader.error(
                    here,
                    f"more than {MAX_RUNS} runs; split the sweep",
                    _axis_field(here, str(path_text)),
                )
    return count


def read_sweep(path: Path) -> SweepSpec:
    """Read and check a sweep file (the runs' problems are checked by `plan_sweep`).

    Raises:
        InputError: the file is not a mapping of the known keys, an axis is not a list,
            range or linspace, zipped axes differ in length, a field is set twice, a solve
            option is unknown or of the wrong type, or the sweep has too many runs.
    """
    path = Path(path)
    document = read_yaml_mapping(path, what="sweep file")
    reader = _Reader(document)
    data = document.data
    for key in data:
        if key not in _KEYS:
            raise reader.error((key,), f"unknown key {key!r} (expected one of: {', '.join(_KEYS)})")
    problem_text = data.get("problem")
    if not isinstance(problem_text, str) or not problem_text.strip():
        raise reader.error(("problem",), "required: the base problem file, relative to this one")
    problem = (path.parent / problem_text).resolve()
    if not problem.is_file():
        raise reader.error(("problem",), f"problem file not found: {problem}")

    named: list[tuple[FieldPath, Override]] = []
    fixed = []
    for path_text, value in reader.mapping(("set",), data.get("set", {})).items():
        override = reader.override(("set", path_text), str(path_text), value)
        fixed.append(override)
        named.append((("set", path_text), override))

    groups = _zip_groups(reader, data.get("zip", []))
    _count_runs(reader, data.get("grid", {}), groups)
    dimensions: list[Dimension] = []
    for path_text, raw in reader.mapping(("grid",), data.get("grid", {})).items():
        location: FieldPath = ("grid", path_text)
        values = reader.axis_values(location, str(path_text), raw)
        override = reader.override(location, str(path_text), values[0])
        named.append((location, override))
        dimensions.append(Dimension("grid", (override.path,), tuple((v,) for v in values)))

    for group_location, group in groups:
        columns: list[list[Any]] = []
        paths: list[FieldPath] = []
        for path_text, raw in reader.mapping(group_location, group).items():
            location = (*group_location, path_text)
            values = reader.axis_values(location, str(path_text), raw)
            if columns and len(values) != len(columns[0]):
                raise reader.error(
                    location,
                    f"zipped axes move together and need as many values each: "
                    f"{len(values)} here, {len(columns[0])} for {format_field(paths[0])}",
                    f"{format_field(group_location)}[{path_text!r}]",
                )
            override = reader.override(location, str(path_text), values[0])
            named.append((location, override))
            paths.append(override.path)
            columns.append(values)
        if columns:
            steps = tuple(zip(*columns, strict=True))
            dimensions.append(Dimension("zip", tuple(paths), steps))
    _check_distinct(reader, named)
    return SweepSpec(
        path=path,
        problem=problem,
        fixed=tuple(fixed),
        dimensions=tuple(dimensions),
        solve=_solve_options(reader, data.get("solve", {})),
    )
