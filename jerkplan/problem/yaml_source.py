"""Read a YAML file into plain Python data and remember the line of every field.

The front end is safe by construction, whatever the file holds:

- at most `MAX_BYTES` are read (a device or FIFO is refused before opening);
- nesting deeper than `MAX_DEPTH` is refused while parsing, before any recursion;
- every node counts against `MAX_NODES`, an alias counting as the whole node it repeats,
  so an "alias bomb" is refused after a bounded amount of work;
- a mapping key must be a plain scalar; merge keys (``<<: *defaults``) are supported,
  with the keys written in the mapping itself taking precedence;
- lines are recorded while composing, at the place an alias is used, never by walking
  what an alias expands to.

libyaml's C parser produces the events when it is installed; the composer and the
constructor are PyYAML's, with the limits above.
"""

from __future__ import annotations

import json
import math
import os
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from yaml.events import (
    AliasEvent,
    MappingEndEvent,
    MappingStartEvent,
    ScalarEvent,
    SequenceEndEvent,
    SequenceStartEvent,
    StreamEndEvent,
)
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from jerkplan.errors import InputError

FieldPath = tuple[str | int, ...]

MAX_BYTES = 1_000_000
"""Largest YAML file read (1 MB); a problem file is a few kB."""
MAX_JSON_BYTES = 64_000_000
"""Largest JSON file read (a previous ``result.json`` given as a knots file)."""
MAX_DEPTH = 32
"""Deepest nesting of lists and mappings; a problem file needs 4."""
MAX_NODES = 50_000
"""Most values in a YAML file, counting each alias as the node it repeats."""
MAX_JSON_NODES = 5_000_000
"""Most values in a JSON file (a long GA history in a ``result.json``)."""
MAX_INT_DIGITS = 30
"""Longest integer literal; longer ones are refused before Python converts them."""

_MERGE_TAG = "tag:yaml.org,2002:merge"
_INT_TAG = "tag:yaml.org,2002:int"
_BaseLoader: type[Any] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@dataclass(frozen=True)
class YamlDocument:
    """A parsed YAML mapping and the 1-based line where each field path starts."""

    path: Path
    data: dict[str, Any]
    lines: dict[FieldPath, int] = field(default_factory=dict)

    def line_of(self, location: FieldPath) -> int | None:
        """The line of ``location`` or of its nearest parent that has one."""
        for end in range(len(location), -1, -1):
            line = self.lines.get(location[:end])
            if line is not None:
                return line
        return None


class _RefusedError(Exception):
    """The file breaks one of the front end's limits; ``line`` is 1-based or None."""

    def __init__(self, message: str, line: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.line = line


def _line(mark: Any) -> int | None:
    return None if mark is None else int(mark.line) + 1


def _kind(node: Node) -> str:
    return "a list" if isinstance(node, SequenceNode) else "a mapping"


class _TooLargeError(_RefusedError):
    """More values than the node budget allows."""


class _BoundedLoader(_BaseLoader):  # type: ignore[misc]
    """PyYAML's safe loader with a composer that enforces the limits and records lines."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self.spent = 0
        self.depth = 0
        self.sizes: dict[int, int] = {}
        self.open_nodes: set[int] = set()
        self.named: dict[str, Node] = {}
        self.lines: dict[FieldPath, int] = {}

    # -- composing, with the limits ------------------------------------------------------

    def get_single_node(self) -> Node | None:
        self.get_event()  # StreamStartEvent
        document = None
        if not self.check_event(StreamEndEvent):
            self.get_event()  # DocumentStartEvent
            document = self.compose_node((), self.peek_event().start_mark)
            self.get_event()  # DocumentEndEvent
        if not self.check_event(StreamEndEvent):
            event = self.get_event()
            raise _RefusedError(
                "expected a single document, found a second one", _line(event.start_mark)
            )
        self.get_event()
        return document

    def _spend(self, count: int, mark: Any) -> None:
        self.spent += count
        if self.spent > MAX_NODES:
            raise _TooLargeError(
                f"more than {MAX_NODES} values (aliases counting as what they repeat): "
                "too large for a jerkplan file",
                _line(mark),
            )

    def compose_node(self, location: FieldPath, mark: Any) -> Node:
        if self.check_event(AliasEvent):
            event = self.get_event()
            self.lines.setdefault(location, _line(event.start_mark) or 0)
            target = self.named.get(event.anchor)
            if target is None:
                raise _RefusedError(
                    f"alias *{event.anchor} refers to no anchor", _line(event.start_mark)
                )
            if id(target) in self.open_nodes:
                raise _RefusedError(
                    f"alias *{event.anchor} refers to a node that contains it",
                    _line(event.start_mark),
                )
            self._spend(self.sizes[id(target)], event.start_mark)
            return target
        event = self.peek_event()
        self.lines.setdefault(location, _line(event.start_mark) or 0)
        self.depth += 1
        if self.depth > MAX_DEPTH and not isinstance(event, ScalarEvent):
            raise _RefusedError(f"nested deeper than {MAX_DEPTH} levels", _line(event.start_mark))
        before = self.spent
        self._spend(1, event.start_mark)
        node: Node
        if isinstance(event, ScalarEvent):
            node = self._scalar()
        elif isinstance(event, SequenceStartEvent):
            node = self._sequence(location)
        elif isinstance(event, MappingStartEvent):
            node = self._mapping(location)
        else:  # pragma: no cover - the parser only yields the events above here
            raise _RefusedError(f"unexpected {type(event).__name__}", _line(event.start_mark))
        self.depth -= 1
        self.sizes[id(node)] = self.spent - before
        self.open_nodes.discard(id(node))
        return node

    def _anchor(self, anchor: str | None, node: Node) -> None:
        if anchor is not None:
            self.named[anchor] = node  # a later anchor of the same name replaces it (YAML 1.2)

    def _scalar(self) -> ScalarNode:
        event = self.get_event()
        tag = event.tag
        if tag is None or tag == "!":
            tag = self.resolve(ScalarNode, event.value, event.implicit)
        if tag == _INT_TAG and len(event.value) > MAX_INT_DIGITS:
            raise _RefusedError(
                f"an integer of {len(event.value)} digits is too large (at most {MAX_INT_DIGITS})",
                _line(event.start_mark),
            )
        node = ScalarNode(tag, event.value, event.start_mark, event.end_mark, style=event.style)
        self._anchor(event.anchor, node)
        return node

    def _sequence(self, location: FieldPath) -> SequenceNode:
        start = self.get_event()
        tag = start.tag
        if tag is None or tag == "!":
            tag = self.resolve(SequenceNode, None, start.implicit)
        node = SequenceNode(tag, [], start.start_mark, None, flow_style=start.flow_style)
        self._anchor(start.anchor, node)
        self.open_nodes.add(id(node))
        index = 0
        while not self.check_event(SequenceEndEvent):
            mark = self.peek_event().start_mark
            node.value.append(self.compose_node((*location, index), mark))
            index += 1
        node.end_mark = self.get_event().end_mark
        return node

    def _mapping(self, location: FieldPath) -> MappingNode:
        start = self.get_event()
        tag = start.tag
        if tag is None or tag == "!":
            tag = self.resolve(MappingNode, None, start.implicit)
        node = MappingNode(tag, [], start.start_mark, None, flow_style=start.flow_style)
        self._anchor(start.anchor, node)
        self.open_nodes.add(id(node))
        while not self.check_event(MappingEndEvent):
            key_mark = self.peek_event().start_mark
            key = self.compose_node((*location, "\0key"), key_mark)
            self.lines.pop((*location, "\0key"), None)
            if not isinstance(key, ScalarNode):
                raise _RefusedError(
                    f"a mapping key must be a plain name or number, found {_kind(key)}",
                    _line(key_mark),
                )
            if key.tag == _MERGE_TAG:
                child: FieldPath = (*location, "<<")
            else:
                child = (*location, key.value)
                self.lines[child] = _line(key_mark) or 0
            value = self.compose_node(child, self.peek_event().start_mark)
            node.value.append((key, value))
        node.end_mark = self.get_event().end_mark
        return node

    # -- constructing ----------------------------------------------------------------------

    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict[Any, Any]:
        """Own keys (duplicates refused), then merged keys that are not already there."""
        mapping: dict[Any, Any] = {}
        merged: list[MappingNode] = []
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE_TAG:
                merged.extend(_merge_sources(value_node))
                continue
            key = self.construct_object(key_node, deep=True)
            if key in mapping:
                raise _RefusedError(f"duplicate key {key!r}", _line(key_node.start_mark))
            mapping[key] = self.construct_object(value_node, deep=True)
        for source in merged:  # earlier sources win over later ones (the YAML merge rule)
            for key, value in self.construct_mapping(source, deep=True).items():
                mapping.setdefault(key, value)
        return mapping

    def construct_yaml_map(self, node: MappingNode) -> Any:
        yield self.construct_mapping(node, deep=True)


def _merge_sources(node: Node) -> list[MappingNode]:
    if isinstance(node, MappingNode):
        return [node]
    if isinstance(node, SequenceNode) and all(isinstance(n, MappingNode) for n in node.value):
        return list(node.value)
    raise _RefusedError(
        "a merge key (<<) takes a mapping or a list of mappings, such as <<: *defaults",
        _line(node.start_mark),
    )


_BoundedLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _BoundedLoader.construct_yaml_map
)


def read_input_text(path: Path, what: str, limit: int) -> str:
    """The UTF-8 text of the regular file ``path``, read no further than ``limit`` bytes.

    Raises:
        InputError: naming ``what``: missing, a folder, a device/pipe/socket, larger than
            ``limit``, unreadable or not UTF-8.
    """
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{what} not found: no such file", file=path) from None
    except OSError as exc:
        raise InputError(f"cannot read the {what}: {exc.strerror or exc}", file=path) from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(f"expected a {what}, found a folder", file=path)
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"expected a {what}, found a device, pipe or socket", file=path)
    if info.st_size > limit:
        raise InputError(f"the {what} is {info.st_size} bytes; at most {limit} are read", file=path)
    try:
        with open(path, "rb") as stream:
            raw = stream.read(limit + 1)
    except OSError as exc:
        raise InputError(f"cannot read the {what}: {exc.strerror or exc}", file=path) from None
    if len(raw) > limit:
        raise InputError(f"the {what} is over {limit} bytes; at most {limit} are read", file=path)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(
            f"not a text file: the {what} is not UTF-8 (byte {exc.start} is {raw[exc.start]:#04x})",
            file=path,
        ) from None


def _parse_yaml(text: str) -> tuple[Any, dict[FieldPath, int]]:
    loader = _BoundedLoader(text)
    try:
        node = loader.get_single_node()
        data = None if node is None else loader.construct_document(node)
        return data, loader.lines
    finally:
        loader.dispose()


def parse_yaml_value(text: str) -> Any:
    """One YAML value from ``text`` (a ``--set`` VALUE), within this module's limits of
    depth, values and integer digits.

    Raises:
        ValueError: not valid YAML or over a limit; the message says which, in one line.
    """
    try:
        data, _ = _parse_yaml(text)
    except _RefusedError as exc:
        raise ValueError(f"not accepted: {exc.message}") from None
    except yaml.MarkedYAMLError as exc:
        raise ValueError(f"not valid YAML: {exc.problem or 'invalid YAML'}") from None
    except yaml.YAMLError:
        raise ValueError("not valid YAML") from None
    except (TypeError, OverflowError) as exc:  # a scalar the constructor rejects
        raise ValueError(f"not valid YAML: {exc}") from None
    return data


def _refuse_constant(name: str) -> float:
    raise _RefusedError(f"{name} is not a number jerkplan accepts")


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    mapping: dict[str, Any] = {}
    for key, value in pairs:
        if key in mapping:
            raise _RefusedError(f"duplicate key {key!r}")
        mapping[key] = value
    return mapping


def _check_json_shape(data: Any) -> None:
    """Depth and size of parsed JSON, iteratively (no recursion)."""
    stack: list[tuple[Any, int]] = [(data, 1)]
    count = 0
    while stack:
        value, depth = stack.pop()
        count += 1
        if count > MAX_JSON_NODES:
            raise _TooLargeError(
                f"more than {MAX_JSON_NODES} values: too large for a jerkplan file"
            )
        if isinstance(value, dict | list):
            if depth > MAX_DEPTH:
                raise _RefusedError(f"nested deeper than {MAX_DEPTH} levels")
            children = value.values() if isinstance(value, dict) else value
            stack.extend((child, depth + 1) for child in children)
        elif isinstance(value, int) and not isinstance(value, bool):
            if abs(value) >= 10**MAX_INT_DIGITS:
                raise _RefusedError(f"an integer of more than {MAX_INT_DIGITS} digits is too large")
        elif isinstance(value, float) and not math.isfinite(value):
            raise _RefusedError("a number too large for a double")


def _parse_json(text: str) -> Any:
    try:
        data = json.loads(text, object_pairs_hook=_unique_pairs, parse_constant=_refuse_constant)
    except RecursionError:
        raise _RefusedError(f"nested deeper than {MAX_DEPTH} levels") from None
    except json.JSONDecodeError as exc:
        raise _RefusedError(f"not valid JSON: {exc.msg}", exc.lineno) from None
    except ValueError as exc:  # e.g. an integer over Python's digit limit
        raise _RefusedError(f"not valid JSON: {exc}") from None
    _check_json_shape(data)
    return data


def _looks_like_json(text: str) -> bool:
    return text.lstrip()[:1] == "{"


def read_yaml_mapping(
    path: Path, *, what: str = "problem file", allow_large_json: bool = False
) -> YamlDocument:
    """Parse ``path`` as a YAML mapping, within the limits of this module.

    Args:
        allow_large_json: accept a JSON file of up to `MAX_JSON_BYTES` (read with the json
            module, without line numbers) when it is over `MAX_BYTES`; for ``result.json``.

    Raises:
        InputError: the file is missing, not a regular file, too large, too deep, not UTF-8,
            not YAML, not a mapping at the top, or breaks a rule above; with its line.
    """
    path = Path(path)
    limit = MAX_JSON_BYTES if allow_large_json else MAX_BYTES
    text = read_input_text(path, what, limit)
    lines: dict[FieldPath, int] = {}
    try:
        if len(text.encode("utf-8")) > MAX_BYTES:
            if not _looks_like_json(text):
                raise _RefusedError(f"a YAML {what} of over {MAX_BYTES} bytes is not read")
            data = _parse_json(text)
        else:
            try:
                data, lines = _parse_yaml(text)
            except _TooLargeError:
                if not (allow_large_json and _looks_like_json(text)):
                    raise
                data = _parse_json(text)  # a long result.json: fast, without lines
    except _RefusedError as exc:
        raise InputError(f"not accepted: {exc.message}", file=path, line=exc.line) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        line = mark.line + 1 if mark is not None else None
        problem = exc.problem or "invalid YAML"
        raise InputError(f"not valid YAML: {problem}", file=path, line=line) from None
    except yaml.YAMLError as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"not valid YAML: {first}", file=path) from None
    except (ValueError, TypeError, OverflowError) as exc:  # a scalar the constructor rejects
        raise InputError(f"not valid YAML: {exc}", file=path) from None
    if not isinstance(data, dict):
        found = "an empty file" if data is None else f"a {type(data).__name__}"
        raise InputError(f"expected a mapping of keys at the top level, found {found}", file=path)
    return YamlDocument(path=path, data=data, lines=lines)


__all__ = [
    "MAX_BYTES",
    "MAX_DEPTH",
    "MAX_NODES",
    "FieldPath",
    "YamlDocument",
    "parse_yaml_value",
    "read_input_text",
    "read_yaml_mapping",
]
