"""Property tests: generated hostile problem files, texts, knots files, URDFs, outputs and
overrides, each run through the command line, must keep the contract (`assert_contract`):
an allowed exit code, no traceback, one line and no file written on exit 2, no input or
unrelated file changed, bounded CPU time; and memory stays bounded over all examples.

Examples are derandomised (the same cases on every run) and few, so that the file takes
seconds; `JERKPLAN_HYPOTHESIS_EXAMPLES` multiplies them for a longer hunt by hand, and
`JERKPLAN_HYPOTHESIS_RANDOM=1` draws new cases on every run.
"""

from __future__ import annotations

import copy
import os
import re
import resource
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.support.hostile_helpers import assert_contract, invoke, snapshot
from tests.support.problem_files import KNOTS, URDF

pytestmark = pytest.mark.slow  # hypothesis runs every contract on many examples

_SCALE = int(os.environ.get("JERKPLAN_HYPOTHESIS_EXAMPLES", "1"))


def _settings(examples: int) -> settings:
    return settings(
        max_examples=examples * _SCALE,
        deadline=None,
        derandomize=not os.environ.get("JERKPLAN_HYPOTHESIS_RANDOM"),
        database=None,
        suppress_health_check=[HealthCheck.too_slow],
    )


BASE: dict[str, Any] = {
    "robot": {"urdf": str(URDF)},
    "task": {
        "start": {"q": ["pi/18", "pi/25"]},
        "goal": {"q": ["4*pi/3", "6*pi/5"]},
        "knots": 2,
        "durations": [2, 2, 2],
    },
    "limits": {"q": {"lower": "-2*pi", "upper": "2*pi"}, "v": 1.2, "a": 1.0, "tau": 1000.0},
    "ga": {"population": 10, "generations": 3},
}

# Paths a mutation may replace or add (added keys the schema knows, and some it does not).
PATHS: list[tuple[str | int, ...]] = [
    ("robot",),
    ("robot", "urdf"),
    ("robot", "base"),
    ("robot", "end_effector"),
    ("robot", "spacecraft"),
    ("robot", "spacecraft", "mass"),
    ("task",),
    ("task", "start"),
    ("task", "start", "q"),
    ("task", "start", "q", 0),
    ("task", "start", "v"),
    ("task", "goal", "q", 1),
    ("task", "goal", "a"),
    ("task", "knots"),
    ("task", "durations"),
    ("task", "durations", 1),
    ("limits",),
    ("limits", "q"),
    ("limits", "q", "lower"),
    ("limits", "v"),
    ("limits", "a"),
    ("limits", "tau"),
    ("limits", "base_force"),
    ("limits", "base_moment"),
    ("limits", "base_attitude"),
    ("objective",),
    ("search",),
    ("search", "q"),
    ("ga",),
    ("ga", "seed"),
    ("ga", "population"),
    ("ga", "generations"),
    ("ga", "target"),
    ("ga", "elitism"),
    ("ga", "mutation"),
    ("ga", "preset"),
    ("sampling",),
    ("sampling", "per_segment"),
    ("extra",),
]
NUMERIC_PATHS = [
    ("task", "start", "q", 0), ("task", "goal", "q", 1), ("task", "durations", 0),
    ("task", "durations", 2), ("limits", "v"), ("limits", "a"), ("limits", "tau"),
    ("limits", "base_force"), ("limits", "base_attitude"), ("ga", "seed"), ("ga", "target"),
    ("sampling", "per_segment"), ("task", "knots"),
]  # fmt: skip

SPECIAL_NUMBERS = [0, -0.0, 1, -1, 2, 1e-300, 5e-324, 1e-3, 1e5, 1e12, 1e13, 1e300,
                   2**31, 2**63 - 1, 2**63, 2**64, 10**29, 0.5, 50, 51, 2000, 2001]  # fmt: skip
SPECIAL_TEXT = ["pi/0", "9**9**9", "2**1000", "__import__('os')", "pi*" * 80, "[/x]",
                "[bold]", "none", "1e400", "-2*pi", "", " ", "nan", "inf", "0,25", "1 2",
                "free-flyer", "peak", "default", "a\x00b"]  # fmt: skip

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**40), max_value=10**40),
    st.sampled_from(SPECIAL_NUMBERS),
)
texts = st.one_of(st.text(max_size=20), st.sampled_from(SPECIAL_TEXT))
scalars = st.one_of(numbers, texts, st.booleans(), st.none())
values = st.recursive(
    scalars,
    lambda children: st.one_of(
        st.lists(children, max_size=6), st.dictionaries(texts, children, max_size=4)
    ),
    max_leaves=12,
)


def _set(data: dict[str, Any], path: tuple[str | int, ...], value: Any) -> None:
    """Put ``value`` at ``path``, creating mappings on the way; lists must have the index."""
    current: Any = data
    for part in path[:-1]:
        if isinstance(current, dict):
            if not isinstance(current.get(part), dict | list):
                current[part] = {}
            current = current[part]
        elif isinstance(current, list) and isinstance(part, int) and part < len(current):
            current = current[part]
        else:
            return
    last = path[-1]
    in_list = isinstance(current, list) and isinstance(last, int) and last < len(current)
    if isinstance(current, dict) or in_list:
        current[last] = value


def _dump(data: Any) -> str:
    return yaml.safe_dump(data, allow_unicode=True, sort_keys=False)


@contextmanager
def _folder() -> Iterator[Path]:
    with tempfile.TemporaryDirectory(prefix="jerkplan-hostile-") as name:
        yield Path(name)


@contextmanager
def _bounded_memory(megabytes: int = 600) -> Iterator[None]:
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    yield
    grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert grown < megabytes, f"peak memory grew by {grown:.0f} MB"


@st.composite
def mutated_problems(draw: st.DrawFn) -> dict[str, Any]:
    data = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 3))):
        _set(data, draw(st.sampled_from(PATHS)), draw(values))
    return data


@_settings(30)
@given(problem=mutated_problems())
def test_mutated_problem_files_keep_the_contract(problem: dict[str, Any]) -> None:
    with _folder() as folder, _bounded_memory():
        path = folder / "p.yaml"
        path.write_text(_dump(problem))
        before = snapshot(folder)
        assert_contract(invoke(["validate", path]), before, folder, kind="problem file")


@_settings(10)
@given(
    changes=st.lists(st.tuples(st.sampled_from(NUMERIC_PATHS), numbers), min_size=1, max_size=2),
    command=st.sampled_from(["evaluate", "bound", "solve"]),
)
def test_extreme_numbers_judged_and_written_keep_the_contract(
    changes: list[tuple[tuple[str | int, ...], Any]], command: str
) -> None:
    """Numbers that may pass the schema go through the bound, the GA or the judge, and the
    writer."""
    data = copy.deepcopy(BASE)
    for path, value in changes:
        _set(data, path, value)
    with _folder() as folder, _bounded_memory():
        path = folder / "p.yaml"
        path.write_text(_dump(data))
        before = snapshot(folder)
        extra = {
            "evaluate": ["--knots", KNOTS, "-q"],
            "bound": [],
            "solve": ["-q", "--force-search", "--no-polish"],  # the GA on 10 x 3, no SLP
        }[command]
        outcome = invoke([command, path, "-o", folder / "r.csv", *extra])
        assert_contract(outcome, before, folder, kind="numbers")
        if outcome.code == 0 or (outcome.code == 3 and command != "bound"):
            assert (folder / "r.csv").is_file() and (folder / "r.json").is_file()


YAML_TOKENS = ["a", "robot", "task", ":", ": ", " ", "\n", "  ", "- ", "[", "]", "{", "}",
               ",", "&x ", "*x", "? ", "<<: ", "!!str ", "!!python/object:os.system ",
               "!!binary ", "!!set ", "'", '"', "#", "|", ">", "---\n", "...\n", "%YAML 1.1\n",
               "\t", "1e400", "~", "\ufeff", "0x1F", "1_000", "2001-01-01", ".nan",
               "\\"]  # fmt: skip


@_settings(40)
@given(pieces=st.lists(st.sampled_from(YAML_TOKENS), max_size=60), what=st.booleans())
def test_token_soup_yaml_keeps_the_contract(pieces: list[str], what: bool) -> None:
    """Text built from YAML's own tokens, as a problem file or as a knots file."""
    with _folder() as folder, _bounded_memory():
        path = folder / "soup.yaml"
        path.write_text("".join(pieces))
        if what:
            args = ["validate", path]
        else:
            problem = folder / "p.yaml"
            problem.write_text(_dump(BASE))
            args = ["evaluate", problem, "--knots", path, "-o", folder / "r.csv", "-q"]
        before = snapshot(folder)
        assert_contract(invoke(args), before, folder, kind="YAML text")


@_settings(20)
@given(
    q=st.lists(st.lists(st.one_of(numbers, texts), max_size=3), max_size=3),
    v=st.one_of(st.lists(st.lists(numbers, min_size=2, max_size=2), max_size=3), values),
    as_result=st.booleans(),
)
def test_generated_knots_files_keep_the_contract(q: Any, v: Any, as_result: bool) -> None:
    body = {"q": q, "v": v}
    with _folder() as folder, _bounded_memory():
        problem = folder / "p.yaml"
        problem.write_text(_dump(BASE))
        knots = folder / "k.yaml"
        knots.write_text(_dump({"knots": {**body, "time": [1, 2]}} if as_result else body))
        before = snapshot(folder)
        outcome = invoke(["evaluate", problem, "--knots", knots, "-o", folder / "r.csv", "-q"])
        assert_contract(outcome, before, folder, kind="knots file")


_ATTRIBUTE = re.compile(r'(\w+)="([^"]*)"')
_URDF_TEXT = URDF.read_text()
_ATTRIBUTES = list(_ATTRIBUTE.finditer(_URDF_TEXT))
URDF_VALUES = ["nan", "0,25", "1e400", "-1", "0", "0 0 0", "", "[/x]", "1 2", "inf", "9" * 400,
               "-0.0", "1e-320", "continuous", "fixed", "prismatic", "floating", "base",
               "joint1", "&lt;"]  # fmt: skip
URDF_INSERTS = ['<mimic joint="joint1"/>', "<!DOCTYPE r [<!ENTITY e 'x'>]>", "<joint/>",
                '<link name="base"/>', "<inertial/>", ""]  # fmt: skip


@_settings(20)
@given(
    index=st.integers(0, len(_ATTRIBUTES) - 1),
    value=st.one_of(st.sampled_from(URDF_VALUES), st.text(max_size=12)),
    insert=st.sampled_from(URDF_INSERTS),
)
def test_mutated_urdfs_keep_the_contract(index: int, value: str, insert: str) -> None:
    match = _ATTRIBUTES[index]
    escaped = value.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")
    text = f"{_URDF_TEXT[: match.start(2)]}{escaped}{_URDF_TEXT[match.end(2) :]}"
    text = text.replace('<joint name="joint2"', insert + '<joint name="joint2"', 1)
    with _folder() as folder, _bounded_memory():
        urdf = folder / "arm.urdf"
        urdf.write_text(text)
        problem = folder / "p.yaml"
        problem.write_text(_dump({**BASE, "robot": {"urdf": str(urdf)}}))
        before = snapshot(folder)
        assert_contract(invoke(["validate", problem]), before, folder, kind="URDF")


STEMS = ["r", "p", "k", "x[/y]", "", ".hidden", "a b"]
SUFFIXES = [".csv", ".CSV", ".json", ".yaml", "", ".csv.json", ".csv/"]
PARENTS = ["", "new/", "new/deeper/", "file/", "folder/"]
KINDS = ["none", "file", "folder", "link to problem", "link to knots", "link to other",
         "dangling link", "link to device", "link to folder"]  # fmt: skip


def _make(folder: Path, target: Path, kind: str) -> None:
    if kind == "none" or os.path.lexists(target) or not target.parent.is_dir():
        return
    links = {
        "link to problem": folder / "p.yaml",
        "link to knots": folder / "k.yaml",
        "link to other": folder / "other.txt",
        "dangling link": folder / "nowhere" / "x.csv",
        "link to device": Path("/dev/null"),
        "link to folder": folder / "folder",
    }
    if kind == "file":
        target.write_text("an old result\n")
    elif kind == "folder":
        target.mkdir()
    else:
        target.symlink_to(links[kind])


@_settings(30)
@given(
    parent=st.sampled_from(PARENTS),
    stem=st.sampled_from(STEMS),
    suffix=st.sampled_from(SUFFIXES),
    csv_kind=st.sampled_from(KINDS),
    json_kind=st.sampled_from(KINDS),
)
def test_generated_output_paths_keep_the_contract(
    parent: str, stem: str, suffix: str, csv_kind: str, json_kind: str
) -> None:
    with _folder() as folder, _bounded_memory():
        problem = folder / "p.yaml"
        problem.write_text(_dump(BASE))
        knots = folder / "k.yaml"
        knots.write_text(KNOTS.read_text())
        (folder / "other.txt").write_text("unrelated\n")
        (folder / "file").write_text("a file where a folder is expected\n")
        (folder / "folder").mkdir()
        text = str(folder / parent) + "/" + stem + suffix
        csv = Path(text)
        _make(folder, csv, csv_kind)
        _make(folder, csv.with_suffix(".json") if csv.suffix else csv, json_kind)
        before = snapshot(folder)
        outcome = invoke(["evaluate", problem, "--knots", knots, "-o", text, "-q"])
        # an output is an existing regular file, or written through a link to "other.txt"
        outputs = {str(p.relative_to(folder)) for p in (csv, csv.with_suffix(".json"))
                   if p.suffix and folder in p.parents}  # fmt: skip
        outputs |= {"other.txt"} if "link to other" in (csv_kind, json_kind) else set()
        assert_contract(outcome, before, folder, kind="output path", may_change=outputs)
        assert problem.read_text() == _dump(BASE) and knots.read_text() == KNOTS.read_text()
        if outcome.code in (0, 3):
            assert os.path.isfile(os.path.realpath(csv)), (text, outcome)
            assert os.path.isfile(os.path.realpath(csv.with_suffix(".json"))), (text, outcome)


OVERRIDE_KEYS = [".".join(str(p) for p in path if isinstance(p, str)) for path in PATHS]


@_settings(20)
@given(
    key=st.one_of(st.sampled_from(OVERRIDE_KEYS), st.text(max_size=12)),
    value=st.one_of(
        st.sampled_from([str(n) for n in SPECIAL_NUMBERS] + SPECIAL_TEXT),
        st.text(max_size=16),
        values.map(lambda v: yaml.safe_dump(v, default_flow_style=True).strip()),
    ),
)
def test_generated_overrides_keep_the_contract(key: str, value: str) -> None:
    with _folder() as folder, _bounded_memory():
        problem = folder / "p.yaml"
        problem.write_text(_dump(BASE))
        before = snapshot(folder)
        outcome = invoke(["validate", problem, "--set", f"{key}={value}"])
        assert_contract(outcome, before, folder, kind="override")
