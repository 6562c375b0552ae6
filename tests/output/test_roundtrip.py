"""Round trips through the real writer: what ``solve``/``evaluate`` write reads back, field by
field, as the object they held in memory; results written before ``schema_version`` still
read (as version 0) and plot."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from jerkplan.output.columns import COLUMN_GROUPS, as_written, csv_columns
from jerkplan.output.plots import FIGURES, write_plots
from jerkplan.output.result_data import ResultData, joint_limits
from jerkplan.output.result_reader import read_document, read_result
from jerkplan.output.result_schema import SCHEMA_VERSION, ResultFile, result_json_bytes
from jerkplan.output.writer import WrittenResult
from jerkplan.problem.knots_file import load_knots
from tests.support.plot_data import JOINTS, V0, evaluated, planar_problem

#: The CSV columns users depend on (docs/formats.md); the writer may only add to them.
CONTRACT_COLUMNS = [
    "time",
    "segment",
    *(f"{p}_{j}" for p in ("q", "qd", "qdd", "jerk", "tau") for j in JOINTS),
    *("base_px", "base_py", "base_pz", "base_qx", "base_qy", "base_qz", "base_qw"),
    *("base_force", "base_moment", "ee_px", "ee_py", "ee_pz", "manipulability"),
]
#: The result.json keys users depend on.
CONTRACT_KEYS = {
    "status": None,
    "objective": {"kind", "value"},
    "knots": {"time", "q", "v"},
    "limits": None,
    "baseline": {"objective", "description"},
    "lower_bound": None,
    "ga": {"seed", "population", "generations", "evaluations", "history"},
    "config": None,
    "versions": {"jerkplan", "pinocchio", "numpy"},
    "wall_time_s": None,
}


def assert_same_result(read: ResultData, memory: ResultData) -> None:
    """Every field equal, the CSV's numbers bit for bit (memory holds them as written)."""
    for field in dataclasses.fields(ResultData):
        a, b = getattr(read, field.name), getattr(memory, field.name)
        if isinstance(b, np.ndarray):
            assert isinstance(a, np.ndarray) and a.shape == b.shape, field.name
            assert a.dtype == b.dtype, field.name
            np.testing.assert_array_equal(a, b, err_msg=field.name)
        else:
            assert a == b, field.name


def test_solve_result_reads_back_as_the_object_held_in_memory(
    solved_result: WrittenResult,
) -> None:
    read = read_result(solved_result.csv_path)

    assert_same_result(read, solved_result.result)
    assert read.document == solved_result.summary
    assert read.blank == frozenset()


def test_in_memory_result_holds_the_report_as_the_csv_writes_it(
    solved_result: WrittenResult,
) -> None:
    report, result = solved_result.report, solved_result.result
    np.testing.assert_array_equal(result.time, as_written(report.times))
    np.testing.assert_array_equal(result.segment, report.segments.astype(np.int64))
    for order, name in enumerate(("q", "qd", "qdd", "jerk")):
        np.testing.assert_array_equal(getattr(result, name), as_written(report.kinematics[order]))
    np.testing.assert_array_equal(result.tau, as_written(report.motion.tau))
    np.testing.assert_array_equal(
        result.base_quaternion, as_written(report.motion.base_pose[:, 3:])
    )
    np.testing.assert_array_equal(
        result.base_force, as_written(np.linalg.norm(report.motion.base_force, axis=1))
    )
    np.testing.assert_array_equal(result.baseline_jerk, as_written(report.baseline_jerk))
    # within the 15 digits of the report's own values
    np.testing.assert_allclose(result.q, report.kinematics[0], rtol=1e-14, atol=1e-300)
    document = solved_result.summary
    assert document.objective.value == report.objective
    assert document.knots.q == report.x.reshape(2, 2, 2)[0].tolist()
    assert {k: v.worst_margin for k, v in document.limits.items()} == {
        limit.kind: limit.worst_margin for limit in report.limits
    }


def test_written_json_is_the_model_byte_for_byte(solved_result: WrittenResult) -> None:
    text = solved_result.json_path.read_bytes()
    document = read_document(solved_result.json_path)

    assert document == solved_result.summary
    assert result_json_bytes(document) == text
    assert json.loads(text)["schema_version"] == SCHEMA_VERSION == document.schema_version


def test_written_files_keep_the_documented_contract(solved_result: WrittenResult) -> None:
    header = solved_result.csv_path.read_text().splitlines()[0].split(",")
    doc = json.loads(solved_result.json_path.read_text())

    assert header == csv_columns(JOINTS)
    assert set(CONTRACT_COLUMNS) <= set(header)
    assert {c for g in COLUMN_GROUPS for c in g.columns(JOINTS)} == set(header)
    for key, inner in CONTRACT_KEYS.items():
        assert key in doc, key
        if inner is not None:
            assert inner <= set(doc[key]), key
    assert {"best", "mean"} <= set(doc["ga"]["history"])
    for entry in doc["limits"].values():
        assert {"worst_margin", "violated"} <= set(entry)
    for key in ("gap", "certified", "bound", "polish", "source", "exact_extremes", "robot"):
        assert key in doc, key


def test_evaluate_result_without_search_round_trips(tmp_path: Path) -> None:
    written = evaluated(tmp_path)
    read = read_result(written.csv_path)

    assert_same_result(read, written.result)
    document = read.document
    assert document is not None and document.ga is None and document.command == "evaluate"
    assert "polish" not in json.loads(written.json_path.read_text())  # solve-only keys
    assert document.polish is None and document.bound is None


def test_result_json_feeds_evaluate_knots(solved_result: WrittenResult) -> None:
    problem = planar_problem()

    x = load_knots(solved_result.json_path, problem)

    np.testing.assert_array_equal(x, solved_result.report.x)


@pytest.mark.slow
def test_result_before_schema_version_reads_as_version_0_and_plots(tmp_path: Path) -> None:
    assert "schema_version" not in json.loads(V0.with_suffix(".json").read_text())

    result = read_result(V0)

    document = result.document
    assert document is not None and document.schema_version == 0
    assert isinstance(document, ResultFile) and document.ga is not None
    assert result.q.shape == (3 * 4, 2)
    limited = {k for k in ("q", "v", "a", "tau", "jerk") if joint_limits(document, k) is not None}
    assert limited == {"q", "v", "a", "tau"}
    report = write_plots(result, tmp_path)
    assert report.skipped == []
    stem = result.csv_path.stem
    assert [p.stem for p in report.written] == [f"{stem}-{spec.name}" for spec in FIGURES]
    # version 0 and version 1 are the same model: it writes back what it read
    assert result_json_bytes(document) == V0.with_suffix(".json").read_bytes()


def test_version_0_knots_feed_evaluate() -> None:
    x = load_knots(V0.with_suffix(".json"), planar_problem())

    assert x.shape == (8,) and np.all(np.isfinite(x))
