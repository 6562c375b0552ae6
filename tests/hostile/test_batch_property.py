"""Property tests of the batch front end: generated sweep files must be refused with one
line (an `InputError`) or planned, in bounded time; generated tamperings of shard folders
must merge or be refused (exit 2) with nothing written outside ``-o`` and no input changed.

Derandomised and few, as `tests.hostile.test_property`; `JERKPLAN_HYPOTHESIS_EXAMPLES`
multiplies them.
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jerkplan.batch.plan import plan_sweep
from jerkplan.batch.spec import read_sweep
from jerkplan.errors import InputError
from tests.support.batch_files import write_sweep
from tests.support.hostile_helpers import Outcome, assert_contract, invoke, snapshot

pytestmark = pytest.mark.slow

_SCALE = int(os.environ.get("JERKPLAN_HYPOTHESIS_EXAMPLES", "1"))


def _settings(examples: int) -> settings:
    return settings(
        max_examples=examples * _SCALE,
        deadline=None,
        derandomize=not os.environ.get("JERKPLAN_HYPOTHESIS_RANDOM"),
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    )


PATHS = ["ga.seed", "task.knots", "limits.tau", "task.durations", "ga.population", "x..y", "a[0]"]
HOSTILE = ["1.." + "9" * 40, "-5..5", "1..100000000", "²", "nan", ".inf", "pi/0", "", "$^$", "../x"]
scalars = st.one_of(
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(HOSTILE),
    st.text(max_size=8),
    st.none(),
    st.booleans(),
)
axes = st.one_of(
    st.lists(scalars, max_size=3),
    st.sampled_from(HOSTILE),
    st.builds(lambda a, b: f"{a}..{b}", st.integers(-3, 3), st.integers(-3, 4)),
    st.builds(
        lambda a, b, n: {"linspace": [a, b, n]},
        scalars,
        scalars,
        st.one_of(st.integers(-2, 4), st.just(10**9), scalars),
    ),
    scalars,
)
blocks = st.dictionaries(st.sampled_from(PATHS), axes, max_size=3)


@st.composite
def sweep_bodies(draw: st.DrawFn) -> dict[str, Any]:
    body: dict[str, Any] = {}
    if draw(st.booleans()):
        body["grid"] = draw(blocks)
    if draw(st.booleans()):
        body["zip"] = draw(st.one_of(blocks, st.lists(blocks, max_size=2), scalars))
    if draw(st.booleans()):
        body["set"] = draw(st.dictionaries(st.sampled_from(PATHS), scalars, max_size=2))
    if draw(st.booleans()):
        body["solve"] = draw(
            st.dictionaries(st.sampled_from(["polish", "knots", "seed", "time_limit"]), scalars)
        )
    return body


@_settings(40)
@given(body=sweep_bodies())
def test_generated_sweep_files_are_planned_or_refused_in_one_line(body: dict[str, Any]) -> None:
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        text = yaml.safe_dump(body, default_flow_style=False, allow_unicode=True)
        sweep = write_sweep(folder, text if body else "")
        before = snapshot(folder)
        started = time.process_time()
        try:
            runs = plan_sweep(read_sweep(sweep))
            outcome = Outcome(0, f"{len(runs)} runs", "", time.process_time() - started)
        except InputError as exc:
            outcome = Outcome(2, "", f"error: {exc}\n", time.process_time() - started)
        assert_contract(outcome, before, folder, kind="sweep file")


@functools.cache
def _shards() -> Path:
    """Two shards of a two-run sweep, made once per session."""
    folder = Path(tempfile.mkdtemp(prefix="jerkplan-shards-"))
    sweep = write_sweep(folder / "study", "grid:\n  ga.seed: [1, 2]\n")
    for i in (1, 2):
        args = ["sweep", sweep, "-o", folder / f"shard{i}", "--shard", f"{i}/2", "--workers", "1"]
        assert invoke([*args, "-q"]).code == 0
    return folder


FILES = ["runs.csv", "sweep.json", "seed=1/run.json", "seed=1/result.json", "seed=1/result.csv"]
VALUES = st.one_of(
    scalars, st.just(10**9), st.just([]), st.just({}), st.just("../../x"), st.just("x" * 300)
)


@st.composite
def tamperings(draw: st.DrawFn) -> tuple[str, str, Any]:
    return (
        draw(st.sampled_from(FILES)),
        draw(st.sampled_from(["cell", "key", "truncate", "bytes"])),
        draw(VALUES),
    )


def _tamper(path: Path, how: str, value: Any, draw_index: int) -> None:
    data = path.read_bytes()
    if how == "truncate":
        path.write_bytes(data[: draw_index % max(len(data), 1)])
    elif how == "bytes":
        path.write_bytes(bytes([draw_index % 256]) * 64 + data[64:])
    elif path.suffix == ".json":
        document = json.loads(data)
        keys = sorted(document) if isinstance(document, dict) else []
        if keys:
            document[keys[draw_index % len(keys)]] = value
        path.write_text(json.dumps(document, allow_nan=True))
    else:
        lines = data.decode().splitlines()
        row = 1 + draw_index % max(len(lines) - 1, 1)
        cells = lines[row].split(",") if row < len(lines) else []
        if cells:
            cells[draw_index % len(cells)] = str(value).replace("\n", " ")
            lines[row] = ",".join(cells)
        path.write_text("\n".join(lines) + "\n")


@_settings(40)
@given(change=tamperings(), index=st.integers(0, 10_000), shard=st.sampled_from([1, 2]))
def test_generated_shard_tamperings_merge_or_are_refused(
    change: tuple[str, str, Any], index: int, shard: int
) -> None:
    name, how, value = change
    with tempfile.TemporaryDirectory() as folder_name:
        folder = Path(folder_name)
        shutil.copytree(_shards(), folder / "w")
        target = folder / "w" / f"shard{shard}" / name
        if not target.exists():  # the run of seed=1 is in shard 1 only
            target = folder / "w" / "shard1" / name
        _tamper(target, how, value, index)
        before = snapshot(folder)
        out = folder / "w" / "merged"
        outcome = invoke(["sweep", "--merge", folder / "w" / "shard1", folder / "w" / "shard2",
                          "-o", out])  # fmt: skip
        outputs = [str(p.relative_to(folder)) for p in out.rglob("*")] if out.exists() else []
        assert_contract(outcome, before, folder, kind="shard folder", may_change=outputs)
        if outcome.code != 2:
            assert {p.name for p in out.iterdir() if p.is_dir()} == {"seed=1", "seed=2"}
