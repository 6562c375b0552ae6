"""Pydantic validation errors as one line a person can act on: file, line, field, message."""

from __future__ import annotations

import difflib
import types
import typing
from typing import Any

from pydantic import BaseModel, ValidationError

from jerkplan.errors import InputError
from jerkplan.problem.schema import ProblemFile, describe_type
from jerkplan.problem.values import SubfieldError
from jerkplan.problem.yaml_source import FieldPath, YamlDocument


def format_field(path: FieldPath) -> str:
    """Dotted field path: ``('limits', 'v', 1)`` -> ``limits.v[1]``."""
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


def _unwrap_model(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _unwrap_model(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        for arg in typing.get_args(annotation):
            found = _unwrap_model(arg)
            if found is not None:
                return found
    return None


def model_at(path: FieldPath) -> type[BaseModel] | None:
    """The schema model of the block at ``path`` (``('robot', 'spacecraft')``), if it is one."""
    model: type[BaseModel] | None = ProblemFile
    for part in path:
        if model is None or not isinstance(part, str) or part not in model.model_fields:
            return None
        model = _unwrap_model(model.model_fields[part].annotation)
    return model


def _data_path(location: tuple[str | int, ...], data: Any) -> FieldPath:
    """Keep the parts of a pydantic location that exist in the data (drops union tags)."""
    path: list[str | int] = []
    current = data
    for part in location:
        in_mapping = isinstance(current, dict) and part in current
        in_list = isinstance(current, list) and isinstance(part, int) and 0 <= part < len(current)
        if in_mapping or in_list:
            path.append(part)
            current = current[part]
        elif isinstance(current, dict) and isinstance(part, str) and part.isidentifier():
            path.append(part)  # a missing field: name it
            current = None
    return tuple(path)


def _schema_message(error: Any, path: FieldPath) -> tuple[FieldPath, str]:
    kind = error["type"]
    if kind == "extra_forbidden":
        key = str(path[-1]) if path else "?"
        model = model_at(path[:-1])
        allowed = sorted(model.model_fields) if model is not None else []
        close = difflib.get_close_matches(key, allowed, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        return path, f"unknown key {key!r}{hint} (expected one of: {', '.join(allowed)})"
    if kind == "missing":
        return path, "required field is missing"
    context = error.get("ctx") or {}
    cause = context.get("error")
    if isinstance(cause, SubfieldError):
        return (*path, *cause.path), str(cause)
    if kind in ("value_error", "assertion_error") and cause is not None:
        return path, str(cause)
    found = error.get("input")
    message = str(error["msg"]).replace("Input should be", "expected")
    return path, f"{message}, found {describe_type(found)} {found!r}"


def validation_error(exc: ValidationError, document: YamlDocument) -> InputError:
    errors = exc.errors(include_url=False)
    first = errors[0]
    path, message = _schema_message(first, _data_path(tuple(first["loc"]), document.data))
    if len(errors) > 1:
        message += f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})"
    return InputError(
        message, file=document.path, line=document.line_of(path), field=format_field(path)
    )
