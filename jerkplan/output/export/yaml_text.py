"""YAML of a message: a small emitter for nested mappings, lists and scalars.

PyYAML's pure-Python emitter takes seconds for a few thousand trajectory points; a message is
only mappings, lists of mappings and lists of scalars, so it is written here directly, in
PyYAML's layout (block mappings, flow lists of scalars) and its float form (``repr``, with
``.0`` before an exponent so that a YAML 1.1 reader, as ``ros2 topic pub`` uses, reads a
float). Strings are double-quoted with every character outside printable ASCII escaped.
"""

from __future__ import annotations

import math
from typing import Any


def scalar(value: Any) -> str:
    """One scalar: bool, int, finite float or string."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{value} has no place in a message")
        text = repr(value)
        if "." not in text and "e" in text:
            text = text.replace("e", ".0e")
        return text
    if isinstance(value, str):
        return quoted(value)
    raise TypeError(f"not a message scalar: {type(value).__name__}")


def quoted(text: str) -> str:
    """A double-quoted YAML string: printable ASCII as it is, every other character as
    ``\\u`` and four hex digits (``\\U`` and eight above U+FFFF), so no reader folds or
    drops a character."""
    out = []
    for char in text:
        code = ord(char)
        if char in '"\\':
            out.append("\\" + char)
        elif 0x20 <= code < 0x7F:
            out.append(char)
        elif code <= 0xFFFF:
            out.append(f"\\u{code:04x}")
        else:
            out.append(f"\\U{code:08x}")
    return '"' + "".join(out) + '"'


_RESOLVED = {"y", "n", "yes", "no", "on", "off", "true", "false", "null"}
"""Plain words a YAML 1.1 reader turns into a bool or null."""


def key(name: str) -> str:
    """A mapping key: plain when it is a field name (letters, digits, underscores, not a
    YAML 1.1 word), else quoted."""
    plain = name[:1].isalpha() and name.isascii() and name.replace("_", "a").isalnum()
    return name if plain and name.lower() not in _RESOLVED else quoted(name)


def _flow(values: list[Any]) -> str:
    return "[" + ", ".join(scalar(v) for v in values) + "]"


def _is_scalars(values: list[Any]) -> bool:
    return all(not isinstance(v, dict | list) for v in values)


def dump(message: dict[str, Any]) -> str:
    """The YAML text of ``message``, ending in a newline."""
    lines: list[str] = []
    _mapping(message, "", lines)
    return "\n".join(lines) + "\n"


def _mapping(mapping: dict[str, Any], indent: str, lines: list[str], first: str = "") -> None:
    """``first`` replaces the indent of the first key (a list item's ``- ``)."""
    for i, (name, value) in enumerate(mapping.items()):
        lead = first if i == 0 and first else indent
        if isinstance(value, dict):
            if not value:
                lines.append(f"{lead}{key(name)}: {{}}")
            elif all(not isinstance(v, dict | list) for v in value.values()):
                inner = ", ".join(f"{key(k)}: {scalar(v)}" for k, v in value.items())
                lines.append(f"{lead}{key(name)}: {{{inner}}}")
            else:
                lines.append(f"{lead}{key(name)}:")
                _mapping(value, indent + "  ", lines)
        elif isinstance(value, list):
            if _is_scalars(value):
                lines.append(f"{lead}{key(name)}: {_flow(value)}")
            else:
                lines.append(f"{lead}{key(name)}:")
                for item in value:
                    if not isinstance(item, dict) or not item:
                        raise TypeError("a list of mappings or of scalars only")
                    _mapping(item, indent + "  ", lines, first=indent + "- ")
        else:
            lines.append(f"{lead}{key(name)}: {scalar(value)}")
