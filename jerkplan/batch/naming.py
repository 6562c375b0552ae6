"""Folder names of a sweep's runs, built from their axis values: stable and filesystem-safe.

A name is ``key=value`` pairs joined by ``_`` in axis order, e.g. ``knots=2_mass=120.5``.
The key is the shortest dotted tail of the axis path that no other axis shares (``knots``
for ``task.knots``; ``start.q.0`` and ``goal.q.0`` for ``task.start.q[0]`` and
``task.goal.q[0]``). A value is its YAML text with list items joined by ``,``; any character
outside ``A-Z a-z 0-9 . , + -`` is written ``%XX`` (its UTF-8 bytes in hex), so names differ
whenever values do and hold no ``/``, space, ``*`` or ``_`` of their own. A name longer than
`MAX_NAME` keeps its first characters and ends with ``~`` and a hash of the whole, and
names that would differ only in letter case get the hash too (case-insensitive file
systems). A sweep without axes has one run, named ``base``.
"""

from __future__ import annotations

import hashlib
import re
import string
from collections.abc import Mapping, Sequence
from typing import Any

from jerkplan.problem.overrides import value_text
from jerkplan.problem.yaml_source import FieldPath

MAX_NAME = 120
"""Longest folder name written in full, in characters."""

SINGLE_RUN = "base"
"""The name of the one run of a sweep without axes."""

_SAFE = frozenset(string.ascii_letters + string.digits + ".,+-")
_NAME = re.compile(r"[A-Za-z0-9_%][A-Za-z0-9.,+%=_~-]*", re.ASCII)


def is_run_name(name: str) -> bool:
    """Whether ``name`` could be a run folder's name: what `run_names` writes (a safe
    character set, no ``/``, not ``.`` or ``..``, at most `MAX_NAME` characters). A name
    read back from a manifest must pass before it is joined to a folder."""
    return len(name) <= MAX_NAME and _NAME.fullmatch(name) is not None


def _encode(text: str) -> str:
    return "".join(
        char if char in _SAFE else "".join(f"%{byte:02X}" for byte in char.encode("utf-8"))
        for char in text
    )


def _value(value: Any) -> str:
    if isinstance(value, list) and not any(isinstance(item, list | dict) for item in value):
        return ",".join(_encode(value_text(item)) for item in value)
    return _encode(value_text(value))


def _parts(path: FieldPath) -> list[str]:
    return [str(part) for part in path]


def axis_keys(paths: Sequence[FieldPath]) -> list[str]:
    """The shortest dotted tail of each path that no other path ends with."""
    keys = []
    for path in paths:
        parts = _parts(path)
        others = [_parts(other) for other in paths if other != path]
        for length in range(1, len(parts) + 1):
            tail = parts[-length:]
            if not any(other[-length:] == tail for other in others):
                break
        keys.append(_encode(".".join(tail)).replace("%5F", "_"))
    return keys


def _hashed(name: str) -> str:
    digest = hashlib.sha256(name.encode("utf-8")).hexdigest()[:10]
    return f"{name[: MAX_NAME - 11]}~{digest}"


def run_names(paths: Sequence[FieldPath], runs: Sequence[Mapping[FieldPath, Any]]) -> list[str]:
    """One folder name per run, from the values its axes take (``runs[i][path]``)."""
    if not paths:
        return [SINGLE_RUN for _ in runs]
    keys = axis_keys(paths)
    names = [
        "_".join(f"{key}={_value(run[path])}" for key, path in zip(keys, paths, strict=True))
        for run in runs
    ]
    folded: dict[str, int] = {}
    for name in names:
        folded[name.lower()] = folded.get(name.lower(), 0) + 1
    return [
        _hashed(name) if len(name) > MAX_NAME or folded[name.lower()] > 1 else name
        for name in names
    ]
