"""The blocks a solve or an evaluate adds to result.json (``time``, ``diagnosis``) reach
`ResultFile` as its typed models, equal to the API's, and a file read back validates to the
same models and the same bytes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pydantic import BaseModel

from jerkplan import api
from jerkplan.errors import InputError
from jerkplan.output.result_schema import (
    DynamicDiagnosisInfo,
    EvaluatedTime,
    KinematicDiagnosisInfo,
    Objective,
    ResultFile,
    TimeInfo,
    result_from_document,
    result_json_bytes,
)
from tests.support.problem_files import PAPER_LIMITS, paper_task

KINEMATIC = "  v: 1.2\n  a: 1.0\n  tau: none\n"
# case: (limits body, task.durations, objective, block key, its model)
CASES = {
    "time": (KINEMATIC, "{total: {min: 2, max: 8}, split: even}", "time", "time", TimeInfo),
    "time-front": (
        KINEMATIC,
        "{total: {min: 2, max: 8}, split: even, points: 3}",
        "[segment-peak-sum, time]",
        "time",
        TimeInfo,
    ),
    "kinematic-diagnosis": (
        "  v: 1.0\n  a: 0.7\n  tau: none\n",  # v and a together cannot be met in 6 s
        "[2, 2, 2]",
        "segment-peak-sum",
        "diagnosis",
        KinematicDiagnosisInfo,
    ),
    "dynamic-diagnosis": (
        PAPER_LIMITS.replace("tau: 3.0", "tau: 0.05"),  # no search meets 0.05 N m in 6 s
        "[2, 2, 2]",
        "segment-peak-sum",
        "diagnosis",
        DynamicDiagnosisInfo,
    ),
}


def _untyped(value: object, where: str) -> list[str]:
    """Where ``value`` holds a mapping that is not a model, or a model with keys its class
    does not declare (both would be untyped blocks in result.json)."""
    if isinstance(value, dict):
        return [where]
    if isinstance(value, list):
        return [p for i, item in enumerate(value) for p in _untyped(item, f"{where}[{i}]")]
    if isinstance(value, BaseModel):
        found = [f"{where}.{key}" for key in value.model_extra or {}]
        for name in type(value).model_fields:
            found += _untyped(getattr(value, name), f"{where}.{name}")
        return found
    return []


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_solve_s_added_blocks_are_typed_from_solver_to_file_and_back(
    case: str, tmp_path: Path
) -> None:
    limits, durations, objective, key, model = CASES[case]
    text = paper_task(limits).replace("durations: [2, 2, 2]", f"durations: {durations}")
    path = tmp_path / "task.yaml"
    path.write_text(text + "search:\n  v: {lower: -5, upper: 5}\n" + f"objective: {objective}\n")
    solution = api.solve(api.load_problem(path))
    written = solution.write(tmp_path / "out.csv")
    summary = written.summary
    block = getattr(summary, key)
    # the block is its model all the way down, and nothing else was added untyped
    assert isinstance(block, model), type(block)
    assert _untyped(block, key) == []
    assert not summary.model_extra, sorted(summary.model_extra or {})
    # the API hands out the very block the file has
    assert block == (solution.time_info if key == "time" else solution.diagnosis)
    # read back: the same models, and written again the same bytes
    data = written.json_path.read_bytes()
    again = ResultFile.model_validate(json.loads(data))
    assert isinstance(getattr(again, key), model)
    assert again == summary
    assert result_json_bytes(again) == data


def test_an_evaluate_s_time_block_is_typed_and_read_back_as_its_own_model(
    tmp_path: Path,
) -> None:
    """``evaluate`` of a time problem writes an `EvaluatedTime` (``source: knots``), a solve a
    `TimeInfo`: each is read back as its own model, to the same bytes."""
    _, durations, objective, _, _ = CASES["time"]
    text = paper_task(KINEMATIC).replace("durations: [2, 2, 2]", f"durations: {durations}")
    path = tmp_path / "task.yaml"
    path.write_text(text + f"objective: {objective}\n")
    problem = api.load_problem(path)
    solved = api.solve(problem).write(tmp_path / "solved.csv")
    solution = api.evaluate(problem, solved.json_path)
    written = solution.write(tmp_path / "again.csv")
    summary = written.summary
    block = summary.time
    assert isinstance(block, EvaluatedTime), type(block)
    assert _untyped(block, "time") == [] and not summary.model_extra
    assert block == solution.evaluated_time and solution.time_info is None
    assert summary.objective == Objective(kind="time", value=block.total)
    assert block.durations == solved.summary.config.task.durations
    data = written.json_path.read_bytes()
    again = ResultFile.model_validate(json.loads(data))
    assert isinstance(again.time, EvaluatedTime) and again == summary
    assert result_json_bytes(again) == data
    first = ResultFile.model_validate(json.loads(solved.json_path.read_bytes()))
    assert isinstance(first.time, TimeInfo)
    # a broken block names its own key, not the union's tag
    broken = json.loads(data)
    broken["time"]["total"] = "long"
    with pytest.raises(InputError) as error:
        result_from_document(broken, written.json_path)
    assert error.value.field == "time.total"
