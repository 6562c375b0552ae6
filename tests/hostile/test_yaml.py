"""The YAML front end against hostile files: bounded time and memory, one line, the line named."""

from __future__ import annotations

import resource
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.errors import InputError
from jerkplan.problem import yaml_source
from jerkplan.problem.yaml_source import MAX_BYTES, MAX_DEPTH, MAX_NODES, read_yaml_mapping
from tests.support.problem_files import paper_task

GOOD = paper_task("  v: 1.2\n")


def _bomb(levels: int) -> str:
    """The "billion laughs": each level repeats the previous one 9 times (425 bytes at 9)."""
    lines = ['l0: &l0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for level in range(1, levels):
        lines.append(f"l{level}: &l{level} [{', '.join([f'*l{level - 1}'] * 9)}]")
    return "\n".join(lines) + "\n"


# (name, file text, the line the message must name or None, a phrase it must contain)
HOSTILE: list[tuple[str, str, int | None, str]] = [
    ("complex key", "? [1, 2]\n: 3\n", 1, "mapping key must be a plain"),
    ("complex key nested", "robot:\n  ? {a: 1}\n  : 3\n", 2, "mapping key must be a plain"),
    ("300 nested brackets", "a: " + "[" * 300 + "]" * 300 + "\n", 1, "nested deeper"),
    (
        "deep block mappings",
        "a:\n" + "".join("  " * i + "k:\n" for i in range(1, 80)),
        None,
        "nested deeper",
    ),
    ("alias bomb", _bomb(9), None, "aliases counting"),
    ("recursive alias", "a: &a [1, *a]\n", 1, "contains it"),
    ("undefined alias", "a: *nowhere\n", 1, "refers to no anchor"),
    ("huge integer", "a: " + "9" * 400 + "\n", 1, "400 digits"),
    ("duplicate key", "a: 1\nb: 2\na: 3\n", 3, "duplicate key 'a'"),
    ("python tag", "a: !!python/object/apply:os.system [echo]\n", 1, "constructor"),
    ("two documents", "a: 1\n---\nb: 2\n", 2, "single document"),
    ("merge of a scalar", "a:\n  <<: 3\n", 2, "merge key"),
    ("NUL byte", 'a: "\x00"\n', None, "not valid YAML"),
    ("a list at the top", "- 1\n- 2\n", None, "mapping of keys"),
    ("empty", "", None, "empty file"),
    ("tab indentation", "a:\n\tb: 1\n", 2, "not valid YAML"),
    ("unclosed quote", 'a: "open\n', None, "not valid YAML"),
    ("many values", "a: [" + ",".join(["1"] * (MAX_NODES + 10)) + "]\n", 1, "more than"),
]


@pytest.mark.parametrize(("name", "text", "line", "phrase"), HOSTILE, ids=[c[0] for c in HOSTILE])
def test_hostile_yaml_is_refused_in_one_line(
    tmp_path: Path, name: str, text: str, line: int | None, phrase: str
) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(text)
    started = time.process_time()
    with pytest.raises(InputError) as caught:
        read_yaml_mapping(path)
    assert time.process_time() - started < 2.0  # CPU time: budget 1 s, twice that for slack
    message = str(caught.value)
    assert phrase in message, message
    assert "\n" not in message
    assert caught.value.file == str(path)
    if line is not None:
        assert caught.value.line == line, message


def test_the_alias_bomb_costs_no_memory_or_time(tmp_path: Path) -> None:
    """425 bytes that expand to 9^9 strings: refused after at most MAX_NODES values."""
    path = tmp_path / "bomb.yaml"
    path.write_text(_bomb(9))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    started = time.process_time()
    with pytest.raises(InputError):
        read_yaml_mapping(path)
    assert time.process_time() - started < 0.5
    grown_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    assert grown_kb < 50_000  # the old reader took 4.5 GB


@pytest.mark.slow
def test_a_1_mb_file_of_junk_is_refused_quickly(tmp_path: Path) -> None:
    path = tmp_path / "junk.yaml"
    path.write_text("a: [" + ",".join(["1.5"] * (MAX_BYTES // 4 - 10)) + "]\n")
    assert path.stat().st_size <= MAX_BYTES
    started = time.process_time()
    with pytest.raises(InputError, match="more than"):
        read_yaml_mapping(path)
    assert time.process_time() - started < 2.0


def test_a_larger_file_is_refused_before_it_is_read(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_bytes(b"a: 1\n" + b"#" * (MAX_BYTES + 1))
    with pytest.raises(InputError, match="at most"):
        read_yaml_mapping(path)


def test_a_device_and_a_folder_are_refused_without_reading(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="device"):
        read_yaml_mapping(Path("/dev/zero"))
    with pytest.raises(InputError, match="folder"):
        read_yaml_mapping(tmp_path)


def test_nesting_up_to_the_limit_is_read(tmp_path: Path) -> None:
    path = tmp_path / "deep.yaml"
    depth = MAX_DEPTH - 1  # the top mapping is one level
    path.write_text("a: " + "[" * depth + "1" + "]" * depth + "\n")
    value = read_yaml_mapping(path).data["a"]
    for _ in range(depth):
        value = value[0]
    assert value == 1


def test_aliases_within_the_budget_are_read_and_lines_are_where_they_are_used(
    tmp_path: Path,
) -> None:
    path = tmp_path / "alias.yaml"
    path.write_text("x: &q [1, 2]\ny:\n  z: 3\n  w: *q\n")
    document = read_yaml_mapping(path)
    assert document.data == {"x": [1, 2], "y": {"z": 3, "w": [1, 2]}}
    assert document.line_of(("y", "w")) == 4
    assert document.line_of(("y", "w", 1)) == 4  # inside the alias: the place it is used
    assert document.line_of(("x", 1)) == 1


def test_merge_keys_are_supported_and_own_keys_win(tmp_path: Path) -> None:
    path = tmp_path / "merge.yaml"
    path.write_text("a: &a {p: 1, q: 2}\nb: &b {q: 9, r: 3}\nc:\n  <<: [*a, *b]\n  p: 7\n")
    data = read_yaml_mapping(path).data
    assert data["c"] == {"p": 7, "q": 2, "r": 3}  # own key first, then the earlier merge


def test_own_duplicate_next_to_a_merge_is_still_refused(tmp_path: Path) -> None:
    path = tmp_path / "merge.yaml"
    path.write_text("a: &a {p: 1}\nc:\n  <<: *a\n  p: 2\n  p: 3\n")
    with pytest.raises(InputError, match="duplicate key 'p'"):
        read_yaml_mapping(path)


def test_a_problem_file_with_a_merge_validates(tmp_path: Path) -> None:
    text = GOOD.replace('  start: {q: ["pi/18", "pi/25"]}', '  start: &s {q: ["pi/18", "pi/25"]}')
    text = text.replace('  goal:  {q: ["4*pi/3", "6*pi/5"]}', "  goal: {<<: *s, q: [4, 3.7]}")
    path = tmp_path / "p.yaml"
    path.write_text(text)
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 0, result.output


@pytest.mark.slow
def test_a_json_knots_file_over_the_yaml_budget_is_read_with_json(tmp_path: Path) -> None:
    path = tmp_path / "r.json"
    history = ", ".join(["1.5"] * (MAX_NODES + 100))
    path.write_text('{"knots": {"q": [[1, 2]], "v": [[0, 0]]}, "history": [' + history + "]}")
    document = yaml_source.read_yaml_mapping(path, what="knots file", allow_large_json=True)
    assert document.data["knots"]["q"] == [[1, 2]]
    with pytest.raises(InputError, match="more than"):
        read_yaml_mapping(path)  # a problem file gets no such allowance


@pytest.mark.slow
def test_json_constants_and_deep_json_are_refused(tmp_path: Path) -> None:
    history = ", ".join(["1"] * (MAX_NODES + 100))
    for tail, phrase in (("NaN", "not a number"), ("[" * 100 + "]" * 100, "nested deeper")):
        path = tmp_path / "r.json"
        path.write_text('{"h": [' + history + '], "x": ' + tail + "}")
        with pytest.raises(InputError, match=phrase):
            read_yaml_mapping(path, what="knots file", allow_large_json=True)


@pytest.mark.parametrize(
    ("name", "text", "line", "phrase"), HOSTILE[:6], ids=[c[0] for c in HOSTILE[:6]]
)
def test_validate_gives_exit_2_and_one_line(
    tmp_path: Path, name: str, text: str, line: int | None, phrase: str
) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(text)
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 2, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)
    assert len(result.output.strip().splitlines()) == 1, result.output


def test_a_value_of_a_megabyte_is_quoted_short(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(GOOD.replace("  v: 1.2", '  v: "' + "1+" * 400_000 + '1"'))
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 2 and "limits.v" in result.output
    assert len(result.output) < 500, len(result.output)
