"""``--set PATH=VALUE``: edits of a problem file's data before it is validated.

A PATH is the dotted path of a field, list items addressed by a 0-based index in brackets:
``task.knots``, ``limits.tau``, ``limits.v.upper[1]``, ``robot.spacecraft.mass``. A VALUE
is one YAML value: a number, a string (``"pi/4"`` is an expression of pi, as in the file), a
flow list (``[2, 2, 2]``) or a flow mapping (``{lower: -1, upper: 1}``).

The edited data goes through the same schema as the file. A key the file does not have may
be added, but a block the file does not have (``robot.spacecraft`` in a file without a
spacecraft) is only created when its required keys come with it, so that an override never
silently leans on a default the user did not choose. An index must name an item that is in
the list. Errors name the override (``--set task.knots=x``), not a line of the file.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import yaml

from jerkplan.errors import InputError
from jerkplan.problem.schema_errors import format_field, model_at
from jerkplan.problem.yaml_source import FieldPath, YamlDocument, parse_yaml_value

MAX_VALUE_LENGTH = 10_000
"""Longest VALUE text accepted, in characters."""

_KEY = r"[A-Za-z_][A-Za-z0-9_-]*"
_PATH = re.compile(rf"{_KEY}(?:\.{_KEY}|\[\d+\])*")
_PART = re.compile(rf"\.?({_KEY})|\[(\d+)\]")


@dataclass(frozen=True)
class Override:
    """One ``--set PATH=VALUE``.

    Attributes:
        text: the override as given, ``PATH=VALUE``.
        path: the field path, e.g. ``("limits", "v", "upper", 1)``.
        value: the VALUE parsed as YAML (plain str, int, float, bool, None, list, dict).
    """

    text: str
    path: FieldPath
    value: Any

    @property
    def key(self) -> str:
        """The PATH in its canonical dotted form: ``limits.v.upper[1]``."""
        return format_field(self.path)

    @property
    def option(self) -> str:
        """How it reads on a command line: ``--set task.knots=3``."""
        return f"--set {self.text}"


def parse_field_path(text: str) -> FieldPath | None:
    """``"limits.v.upper[1]"`` -> ``("limits", "v", "upper", 1)``; None if not such a path."""
    if not _PATH.fullmatch(text):
        return None
    parts: list[str | int] = []
    for match in _PART.finditer(text):
        key, index = match.groups()
        parts.append(key if key is not None else int(index))
    return tuple(parts)


def _check_plain(value: Any, where: str) -> None:
    """Only what a JSON result can record: no dates, no NaN or infinity, string keys."""
    if isinstance(value, bool) or value is None or isinstance(value, int | str):
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise InputError(f"expected a finite number, found {value!r}", field=where)
        return
    if isinstance(value, list):
        for item in value:
            _check_plain(item, where)
        return
    if isinstance(value, dict):
        for key, item in value.items():
            if not isinstance(key, str):
                raise InputError(f"expected text keys in a mapping, found {key!r}", field=where)
            _check_plain(item, where)
        return
    raise InputError(
        f"expected a YAML number, string, list or mapping, found {type(value).__name__} "
        f"{value!r} (quote it to pass it as text)",
        field=where,
    )


def parse_override(text: str) -> Override:
    """Parse one ``PATH=VALUE``.

    Raises:
        InputError: no ``=``, a PATH that is not a dotted field path, or a VALUE that is not
            one YAML value (named as ``--set TEXT``).
    """
    where = f"--set {text if len(text) <= 80 else text[:75] + ' ...'}"
    path_text, equals, value_text = text.partition("=")
    if not equals:
        raise InputError(
            "expected PATH=VALUE, e.g. task.knots=3 or limits.tau=[2, 2.5]", field=where
        )
    path = parse_field_path(path_text.strip())
    if path is None:
        raise InputError(
            f"expected a dotted field path such as task.knots or limits.v.upper[1], "
            f"found {path_text.strip()!r}",
            field=where,
        )
    if not value_text.strip():
        raise InputError("expected a value after '='", field=where)
    if len(value_text) > MAX_VALUE_LENGTH:
        raise InputError(f"value longer than {MAX_VALUE_LENGTH} characters", field=where)
    try:
        value = parse_yaml_value(value_text)  # bounded: depth, values, aliases, digits
    except ValueError as exc:
        raise InputError(f"the value is {exc}", field=where) from None
    _check_plain(value, where)
    return Override(text=text, path=path, value=value)


def parse_overrides(texts: Iterable[str]) -> tuple[Override, ...]:
    """Parse every ``PATH=VALUE``; a PATH given twice, or inside another one, is an error."""
    overrides = tuple(parse_override(text) for text in texts)
    for i, later in enumerate(overrides):
        for earlier in overrides[:i]:
            shorter = min(len(earlier.path), len(later.path))
            if earlier.path[:shorter] == later.path[:shorter]:
                raise InputError(
                    f"{later.key} is already set by {earlier.option}; give each field once",
                    field=later.option,
                )
    return overrides


def _kind(value: Any) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    return repr(value)


def _apply_one(
    data: dict[str, Any], override: Override, created: dict[FieldPath, Override], file: Path
) -> None:
    """Set ``override`` in ``data``; note every block it had to create in ``created``."""

    def fail(message: str) -> InputError:
        return InputError(message, file=file, field=override.option)

    container: Any = data
    path = override.path
    for depth, part in enumerate(path):
        here = path[: depth + 1]
        last = depth == len(path) - 1
        if isinstance(part, int):
            if not isinstance(container, list):
                shown = format_field(path[:depth])
                raise fail(f"{shown} is {_kind(container)}, not a list: an index cannot pick in it")
            if part >= len(container):
                shown = format_field(path[:depth])
                raise fail(
                    f"index {part} is past the end of {shown} ({len(container)} items, "
                    f"indices 0..{len(container) - 1})"
                )
        elif not isinstance(container, dict):
            shown = format_field(path[:depth])
            raise fail(f"{shown} is {_kind(container)}, not a mapping: set {shown} itself")
        if last:
            container[part] = copy.deepcopy(override.value)
            return
        if isinstance(container, dict) and part not in container:
            if isinstance(path[depth + 1], int):
                raise fail(f"the problem file has no list {format_field(here)} to index")
            container[part] = {}
            created.setdefault(here, override)
        container = container[part]


def _check_created_blocks(
    data: dict[str, Any], created: dict[FieldPath, Override], file: Path
) -> None:
    """A block the file did not have must come with its required keys."""
    for block_path, first in created.items():
        model = model_at(block_path)
        if model is None:
            continue
        block: Any = data
        for part in block_path:
            block = block[part]
        required = [name for name, info in model.model_fields.items() if info.is_required()]
        missing = [name for name in required if name not in block]
        if missing:
            shown = format_field(block_path)
            needed = ", ".join(f"--set {shown}.{name}=..." for name in missing)
            raise InputError(
                f"the problem file has no {shown} block; to add one, give its required "
                f"keys too ({needed})",
                file=file,
                field=first.option,
            )


def _drop_lines(lines: dict[FieldPath, int], paths: Sequence[FieldPath]) -> dict[FieldPath, int]:
    """Line records of the file minus those of the overridden fields and what is below them."""
    return {
        location: line
        for location, line in lines.items()
        if not any(location[: len(path)] == path for path in paths)
    }


def apply_overrides(document: YamlDocument, overrides: Sequence[Override]) -> YamlDocument:
    """The document with ``overrides`` applied, in order, to a copy of its data.

    Raises:
        InputError: an index into something that is not a list or past its end, a key inside
            a value that is not a mapping, or a new block without its required keys; the
            ``field`` is the override (``--set PATH=VALUE``).
    """
    if not overrides:
        return document
    data = copy.deepcopy(document.data)
    created: dict[FieldPath, Override] = {}
    for override in overrides:
        _apply_one(data, override, created, document.path)
    _check_created_blocks(data, created, document.path)
    lines = _drop_lines(document.lines, [override.path for override in overrides])
    return replace(document, data=data, lines=lines)


def _related(a: FieldPath, b: FieldPath) -> bool:
    shorter = min(len(a), len(b))
    return a[:shorter] == b[:shorter]


def attribute_error(error: InputError, overrides: Sequence[Override], file: Path) -> InputError:
    """Name the override an error of the edited problem comes from.

    An error at (or above, or below) an overridden field becomes ``FILE: --set PATH=VALUE:
    [FIELD: ]MESSAGE``, with no line (the value is not in the file). Any other error of the
    edited problem keeps its place in the file and says which overrides were applied.
    """
    if not overrides or error.file != str(file) or (error.field or "").startswith("--set "):
        return error
    field_path = parse_field_path(error.field) if error.field else None
    if field_path is not None:
        for override in reversed(overrides):
            if _related(field_path, override.path):
                message = error.message
                if field_path != override.path:
                    message = f"{error.field}: {message}"
                return InputError(message, file=file, field=override.option)
    applied = ", ".join(override.option for override in overrides)
    return InputError(
        f"{error.message} (with {applied})", file=file, line=error.line, field=error.field
    )


def recorded(overrides: Sequence[Override]) -> dict[str, Any]:
    """The overrides as result.json records them: canonical PATH -> parsed VALUE, in order."""
    return {override.key: copy.deepcopy(override.value) for override in overrides}


def value_text(value: Any) -> str:
    """A plain value as one line of flow YAML that parses back to it: ``3``, ``pi/4``,
    ``[2, 2.5]``, ``{lower: -1, upper: 1}``."""
    text = yaml.safe_dump(value, default_flow_style=True, width=1_000_000, sort_keys=False)
    text = text.strip()
    if text.endswith("\n..."):
        text = text[: -len("\n...")]
    return text.removesuffix("...").strip()


def override_from_value(path_text: str, value: Any, *, where: str) -> Override:
    """An override from a PATH and an already parsed VALUE (a sweep file's axis).

    Raises:
        InputError: PATH is not a dotted field path or VALUE not a plain value; ``field`` is
            ``where``.
    """
    path = parse_field_path(path_text)
    if path is None:
        raise InputError(
            f"expected a dotted field path such as task.knots or limits.v.upper[1], "
            f"found {path_text!r}",
            field=where,
        )
    _check_plain(value, where)
    return Override(text=f"{format_field(path)}={value_text(value)}", path=path, value=value)
