"""Bounded readers of what a sweep reads back: sweep.json, run.json, result.json, runs.csv.

Everything in a sweep folder is input: it may have been edited, truncated, or made by
someone else (a shard from another machine). Each reader refuses, before allocating in
proportion to it, a file over its byte bound, JSON nested deeper than `MAX_DEPTH` or with
more than `MAX_VALUES` values, NaN or infinity, and integers past Python's digit limit;
what it returns is of the type it promises.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from jerkplan.errors import InputError
from jerkplan.problem.yaml_source import read_input_text

MAX_RUNS = 100_000
"""Most runs a sweep may have: a sweep file's product, a runs.csv's rows."""
MAX_SWEEP_JSON_BYTES = 128_000_000
"""Largest sweep.json read: 100,000 runs of about 1 kB each, with room."""
MAX_RUNS_CSV_BYTES = 128_000_000
"""Largest runs.csv read: 100,000 rows of about 1 kB each, with room."""
MAX_RUN_JSON_BYTES = 1_000_000
"""Largest run.json read (a few hundred bytes is usual)."""
MAX_RESULT_JSON_BYTES = 64_000_000
"""Largest result.json read (a long GA history)."""
MAX_DEPTH = 32
"""Deepest nesting of lists and objects in any of them."""
MAX_VALUES = 20_000_000
"""Most values (objects, lists, scalars) in one JSON artifact."""


class _RefusedError(ValueError):
    pass


def _constant(name: str) -> Any:
    raise _RefusedError(f"{name} is not a number a jerkplan artifact holds")


def _check_shape(data: Any) -> None:
    """Depth and count of parsed JSON, iteratively (no recursion)."""
    stack: list[tuple[Any, int]] = [(data, 1)]
    count = 0
    while stack:
        value, depth = stack.pop()
        count += 1
        if count > MAX_VALUES:
            raise _RefusedError(f"more than {MAX_VALUES} values")
        if isinstance(value, dict | list):
            if depth > MAX_DEPTH:
                raise _RefusedError(f"nested deeper than {MAX_DEPTH} levels")
            stack.extend(
                (child, depth + 1)
                for child in (value.values() if isinstance(value, dict) else value)
            )


def parse_json_object(text: str) -> dict[str, Any]:
    """``text`` as a JSON object, within the bounds above.

    Raises:
        ValueError: not JSON, not an object, or out of bounds (the message says which).
    """
    try:
        data = json.loads(text, parse_constant=_constant)
    except RecursionError:
        raise _RefusedError(f"nested deeper than {MAX_DEPTH} levels") from None
    except json.JSONDecodeError as exc:
        raise _RefusedError(f"not valid JSON: {exc.msg} (line {exc.lineno})") from None
    except ValueError as exc:  # an integer over Python's digit limit
        raise _RefusedError(f"not valid JSON: {str(exc)[:80]}") from None
    _check_shape(data)
    if not isinstance(data, dict):
        raise _RefusedError(f"expected a JSON object, found a {type(data).__name__}")
    return data


def read_json_object(path: Path, what: str, limit: int) -> dict[str, Any]:
    """The JSON object in the regular file ``path`` of at most ``limit`` bytes.

    Raises:
        InputError: naming ``path``: missing, not a regular file, too large, not UTF-8,
            not JSON, not an object, or out of bounds.
    """
    text = read_input_text(path, what, limit)
    try:
        return parse_json_object(text)
    except ValueError as exc:
        raise InputError(f"not a {what} jerkplan wrote: {exc}", file=path) from None


def optional_json_object(path: Path, what: str, limit: int) -> dict[str, Any] | None:
    """`read_json_object`, or None when the file is missing or not acceptable (a run that
    ``--resume`` runs again)."""
    try:
        return read_json_object(path, what, limit)
    except InputError:
        return None
