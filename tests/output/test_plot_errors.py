"""``jerkplan plot`` on a result it cannot read: one line naming the file and the field,
exit 2, no traceback, nothing written."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.output.writer import WrittenResult

Doc = dict[str, Any]
DEEP = "__deep__"
"""Stands for 5000 nested lists in an edited JSON (json.dumps could not write them)."""


@pytest.fixture(scope="module")
def good(solved_result: WrittenResult) -> tuple[str, str]:
    """The CSV and JSON text of a real solve result."""
    return solved_result.csv_path.read_text(), solved_result.json_path.read_text()


def _plot(csv_path: Path, out: Path) -> tuple[int, str]:
    """Run ``jerkplan plot`` in-process; (exit code, stderr)."""
    run = CliRunner().invoke(app, ["plot", str(csv_path), "-o", str(out)])
    assert not isinstance(run.exception, Exception) or isinstance(run.exception, SystemExit), (
        run.exception
    )
    return run.exit_code, run.stderr


def _set(path: str, value: object) -> Callable[[Doc], None]:
    """An edit of a parsed result.json: set the value at a dotted path."""

    def edit(doc: Doc) -> None:
        *parents, last = path.split(".")
        node: Any = doc
        for part in parents:
            node = node[int(part)] if isinstance(node, list) else node[part]
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value

    return edit


def _rename(path: str, new: str) -> Callable[[Doc], None]:
    def edit(doc: Doc) -> None:
        *parents, last = path.split(".")
        node: Any = doc
        for part in parents:
            node = node[part]
        node[new] = node.pop(last)

    return edit


# (case, edit of the parsed JSON, expected field, words in the message)
BAD_JSON: list[tuple[str, Callable[[Doc], None], str, str]] = [
    ("newer schema_version", _set("schema_version", 2), "schema_version", "newer"),
    ("schema_version not an integer", _set("schema_version", "1.0"), "schema_version",
     "integer"),
    ("renamed key", _rename("limits", "limit"), "limits", "missing"),
    ("renamed limit", _rename("config.limits.tau", "torque"), "config.limits.tau", "missing"),
    ("limit line dropped", _rename("config.limits.v.upper", "hi"), "config.limits.v.upper",
     "missing"),
    ("seed 1e400", _set("ga.seed", 1e400), "ga.seed", "finite"),
    ("NaN objective", _set("objective.value", float("nan")), "objective.value", "finite"),
    ("absurd population", _set("ga.population", 10**30), "ga.population", "less than"),
    ("fractional count", _set("ga.evaluations", 12.5), "ga.evaluations", "integer"),
    ("string for a number", _set("baseline.objective", "7.2"), "baseline.objective", "number"),
    ("bad status", _set("status", "done"), "status", "feasible"),
    ("knot row too long", _set("knots.q.0", [0.1, 0.2, 0.3]), "knots.q[0]", "per joint"),
    ("limit of the wrong length", _set("config.limits.a.lower", [-1.0]),
     "config.limits.a.lower", "per joint"),
    ("other joints", _set("robot.joint_names", ["a", "b"]), "config.robot.joint_names",
     "differs"),
    ("deeply nested", _set("config.ga", DEEP), "", "nested"),
]  # fmt: skip


@pytest.mark.parametrize(("case", "edit", "field", "words"), BAD_JSON, ids=[c[0] for c in BAD_JSON])
def test_plot_refuses_a_json_that_does_not_match(
    good: tuple[str, str],
    tmp_path: Path,
    case: str,
    edit: Callable[[Doc], None],
    field: str,
    words: str,
) -> None:
    csv_path, json_path = tmp_path / "result.csv", tmp_path / "result.json"
    csv_path.write_text(good[0])
    doc = json.loads(good[1])
    edit(doc)
    text = json.dumps(doc, indent=2).replace(json.dumps(DEEP), "[" * 5000 + "]" * 5000)
    json_path.write_text(text)

    code, stderr = _plot(csv_path, tmp_path / "figures")

    assert code == 2, stderr
    assert stderr.count("\n") == 1 and "Traceback" not in stderr
    where = f"{json_path}: {field}: " if field else f"{json_path}: "
    assert stderr.startswith(f"error: {where}"), stderr
    assert words in stderr
    assert not (tmp_path / "figures").exists()


def test_plot_names_the_field_of_an_integer_too_long_for_python(
    good: tuple[str, str], tmp_path: Path
) -> None:
    csv_path, json_path = tmp_path / "result.csv", tmp_path / "result.json"
    csv_path.write_text(good[0])
    json_path.write_text(good[1].replace('"seed": 3', '"seed": ' + "9" * 5000))

    code, stderr = _plot(csv_path, tmp_path / "figures")

    assert code == 2 and stderr.startswith(f"error: {json_path}: ga.seed: "), stderr


def _set_cell(text: str, line: int, column: int, value: str) -> str:
    """``text`` with the cell of 0-based ``column`` on 1-based ``line`` replaced."""
    lines = text.splitlines()
    cells = lines[line - 1].split(",")
    cells[column] = value
    lines[line - 1] = ",".join(cells)
    return "\n".join(lines) + "\n"


BAD_CSV: list[tuple[str, Callable[[str], str], str, str]] = [
    ("another program's CSV", lambda text: "date,open,close\n2024-01-02,1,2\n", "time",
     "not a jerkplan result CSV"),
    ("missing column", lambda text: "\n".join(
        ",".join(c for i, c in enumerate(row.split(",")) if i != 11)
        for row in text.splitlines()), "tau_joint2", "missing"),
    ("infinite value", lambda text: _set_cell(text, 4, 2, "inf"), "q_joint1", "magnitude"),
    ("absurd value", lambda text: _set_cell(text, 5, 3, "-1e200"), "q_joint2", "magnitude"),
]  # fmt: skip


@pytest.mark.parametrize(("case", "edit", "field", "words"), BAD_CSV, ids=[c[0] for c in BAD_CSV])
def test_plot_refuses_a_csv_it_cannot_read(
    good: tuple[str, str],
    tmp_path: Path,
    case: str,
    edit: Callable[[str], str],
    field: str,
    words: str,
) -> None:
    csv_path = tmp_path / "result.csv"
    csv_path.write_text(edit(good[0]))
    (tmp_path / "result.json").write_text(good[1])

    code, stderr = _plot(csv_path, tmp_path / "figures")

    assert code == 2, stderr
    assert stderr.count("\n") == 1 and "Traceback" not in stderr
    assert stderr.startswith(f"error: {csv_path}"), stderr
    assert f": {field}: " in stderr and words in stderr
    assert not (tmp_path / "figures").exists()


@pytest.mark.slow
def test_plot_error_from_the_real_command_line(good: tuple[str, str], tmp_path: Path) -> None:
    csv_path, json_path = tmp_path / "r.csv", tmp_path / "r.json"
    csv_path.write_text(good[0])
    json_path.write_text(good[1].replace('"schema_version": 1', '"schema_version": 99'))

    process = subprocess.run(
        [sys.executable, "-m", "jerkplan", "plot", str(csv_path)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )

    assert process.returncode == 2
    assert process.stdout == "" and "Traceback" not in process.stderr
    assert process.stderr.startswith(f"error: {json_path}: schema_version: result format")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "r.json"]
