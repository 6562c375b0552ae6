"""read_result: a jerkplan CSV (and JSON) reads back; anything else is an InputError that says
where (file, line, column) and writes nothing."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from jerkplan.errors import InputError
from jerkplan.output.result_data import ga_history, joint_limits
from jerkplan.output.result_reader import read_result
from jerkplan.output.writer import WrittenResult
from tests.support.plot_data import (
    DURATIONS,
    JOINTS,
    PER_SEGMENT,
    evaluated,
    kinematic_only,
)


def test_full_result_reads_back_with_its_summary(solved_result: WrittenResult) -> None:
    result = read_result(solved_result.csv_path)

    n_samples = len(DURATIONS) * PER_SEGMENT
    assert result.joint_names == JOINTS
    assert result.q.shape == result.jerk.shape == (n_samples, 2)
    assert result.tau is not None and result.tau.shape == (n_samples, 2)
    assert result.base_quaternion is not None and result.base_quaternion.shape == (n_samples, 4)
    assert result.baseline_jerk is not None
    np.testing.assert_allclose(result.knot_times, [2.0, 4.0], atol=1e-12)
    np.testing.assert_allclose(result.q[0], [math.pi / 18, math.pi / 25], atol=1e-12)
    s = result.document
    assert s is not None and result.json_path == solved_result.json_path
    assert (s.robot.name, s.status) == ("planar2dof", solved_result.summary.status)
    assert s.objective.value == solved_result.summary.objective.value
    best, _ = ga_history(s)
    assert best is not None and best.size == 6
    q = joint_limits(s, "q")
    assert q is not None and q.upper == pytest.approx([2 * math.pi, 2 * math.pi])
    assert s.config.limits.base_force == 5.0 and s.config.limits.base_attitude is None


def test_kinematic_result_without_json_has_no_optional_parts(tmp_path: Path) -> None:
    result = read_result(kinematic_only(evaluated(tmp_path).csv_path))

    assert result.document is None
    optional = (result.tau, result.base_force, result.ee_position, result.baseline_jerk)
    assert all(part is None for part in optional)


def _lines(folder: Path) -> list[str]:
    """The lines of a valid kinematic CSV written into ``folder``."""
    folder.mkdir()
    return kinematic_only(evaluated(folder).csv_path).read_text().splitlines()


def _set_cell(lines: list[str], line: int, column: str, value: str) -> list[str]:
    """``lines`` with the cell of ``column`` on 1-based file ``line`` replaced."""
    header = lines[0].split(",")
    cells = lines[line - 1].split(",")
    cells[header.index(column)] = value
    return [*lines[: line - 1], ",".join(cells), *lines[line:]]


def _drop_column(lines: list[str], column: str) -> list[str]:
    index = lines[0].split(",").index(column)
    return [",".join(c for i, c in enumerate(row.split(",")) if i != index) for row in lines]


# (case, edit of the valid CSV's lines -> file text, expected field, expected line, words)
BAD_CSVS: list[tuple[str, Callable[[list[str]], str], str | None, int | None, str]] = [
    ("empty file", lambda lines: "", None, None, "empty"),
    ("header only", lambda lines: lines[0] + "\n", None, 1, "no sample rows"),
    ("not a CSV", lambda lines: '{"status": "feasible"}\n', "time", 1, "not a jerkplan"),
    ("no segment", lambda lines: "\n".join(_drop_column(lines, "segment")), "segment", 1, ""),
    ("no q columns", lambda lines: "time,segment\n0,0\n", "q_<joint>", 1, "q_<joint>"),
    ("no jerk column", lambda lines: "\n".join(_drop_column(lines, "jerk_joint2")), "jerk_joint2",
     None, "jerk_joint2"),
    ("no qdd group", lambda lines: "\n".join(
        _drop_column(_drop_column(lines, "qdd_joint1"), "qdd_joint2")), "qdd_joint1", None,
     "no column qdd_joint1"),
    ("non-numeric", lambda lines: "\n".join(_set_cell(lines, 5, "qd_joint2", "fast")), "qd_joint2",
     5, "'fast'"),
    ("infinite cell", lambda lines: "\n".join(_set_cell(lines, 6, "q_joint1", "inf")), "q_joint1",
     6, "magnitude"),
    ("absurd cell", lambda lines: "\n".join(_set_cell(lines, 7, "jerk_joint1", "1e300")),
     "jerk_joint1", 7, "magnitude"),
    ("another program's CSV", lambda lines: "date,open,close\n2024-01-02,1.0,2.0\n", "time", 1,
     "not a jerkplan"),
    ("ragged row", lambda lines: "\n".join([*lines[:6], lines[6] + ",0.0", *lines[7:]]), None, 7,
     "cells"),
    ("time decreasing", lambda lines: "\n".join(_set_cell(lines, 9, "time", "0.0")), "time", 9,
     "decreases"),
    ("fractional segment", lambda lines: "\n".join(_set_cell(lines, 4, "segment", "0.5")),
     "segment", 4, "segment index"),
]  # fmt: skip


@pytest.mark.parametrize(
    ("case", "edit", "field", "line", "words"), BAD_CSVS, ids=[c[0] for c in BAD_CSVS]
)
def test_bad_csv_names_file_field_and_line_and_writes_nothing(
    tmp_path: Path,
    case: str,
    edit: Callable[[list[str]], str],
    field: str | None,
    line: int | None,
    words: str,
) -> None:
    lines = _lines(tmp_path / "good")
    (tmp_path / "bad").mkdir()
    bad = tmp_path / "bad" / "bad.csv"
    bad.write_text(edit(lines))

    with pytest.raises(InputError) as caught:
        read_result(bad)

    error = caught.value
    assert (error.file, error.field, error.line) == (str(bad), field, line), error.formatted()
    assert words in error.message
    assert error.formatted().startswith(str(bad))
    assert [p.name for p in bad.parent.iterdir()] == ["bad.csv"]


def test_missing_file_and_binary_file_are_input_errors(tmp_path: Path) -> None:
    binary = tmp_path / "plot.csv"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe")

    for path, words in ((tmp_path / "nowhere.csv", "no such file"), (binary, "not a text")):
        with pytest.raises(InputError, match=words) as caught:
            read_result(path)
        assert caught.value.file == str(path)
    assert [p.name for p in tmp_path.iterdir()] == ["plot.csv"]


def test_malformed_json_beside_the_csv_is_an_input_error_with_its_line(tmp_path: Path) -> None:
    csv_path = evaluated(tmp_path).csv_path
    json_path = csv_path.with_suffix(".json")
    json_path.write_text('{\n  "status": "feasible",\n  "objective": {"kind": }\n}\n')

    with pytest.raises(InputError) as caught:
        read_result(csv_path)

    assert (caught.value.file, caught.value.line) == (str(json_path), 3)


def test_json_limit_of_the_wrong_length_names_the_field(tmp_path: Path) -> None:
    csv_path = evaluated(tmp_path).csv_path
    json_path = csv_path.with_suffix(".json")
    doc = json.loads(json_path.read_text())
    doc["config"]["limits"]["v"]["upper"] = [4.5, 4.5, 4.5]
    json_path.write_text(json.dumps(doc))

    with pytest.raises(InputError, match="expected 2 entries") as caught:
        read_result(csv_path)

    assert caught.value.field == "config.limits.v.upper"
