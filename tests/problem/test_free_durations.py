"""``task.durations`` as a mapping: what it resolves to, and every bad form as exit 2."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.problem.loader import load_problem
from tests.support.problem_files import PAPER_LIMITS, paper_task

FIXED = paper_task(PAPER_LIMITS)


def _write(tmp_path: Path, durations: str, objective: str = "segment-peak-sum") -> Path:
    path = tmp_path / "problem.yaml"
    text = FIXED.replace("durations: [2, 2, 2]", f"durations: {durations}")
    path.write_text(text + f"objective: {objective}\n")
    return path


def test_a_fixed_total_split_evenly_is_the_list_it_stands_for(tmp_path: Path) -> None:
    listed = load_problem(_write(tmp_path, "[2, 2, 2]"))
    mapped = load_problem(_write(tmp_path, "{total: 6, split: even}"))
    np.testing.assert_array_equal(mapped.spline.durations, listed.spline.durations)
    assert listed.free_durations is None and "free_durations" not in listed.config["task"]
    assert mapped.free_durations is not None and not mapped.free_durations.total_free


def test_a_free_total_is_planned_at_its_largest_total_and_given_fractions_kept(
    tmp_path: Path,
) -> None:
    problem = load_problem(
        _write(tmp_path, "{total: {min: 3, max: 9}, split: [0.25, 0.5, 0.25]}", "time")
    )
    free = problem.free_durations
    assert free is not None and free.split == "given"
    np.testing.assert_allclose(problem.spline.durations, [2.25, 4.5, 2.25], rtol=1e-15)
    assert problem.objectives == ("time",)
    assert problem.config["task"]["free_durations"]["total"] == {"min": 3.0, "max": 9.0}


BAD = [
    ("{total: {min: 5, max: 2}}", "time", "task.durations.total", "min below max"),
    ("{total: {min: 0, max: 2}}", "time", "task.durations.total.min", "greater than 0"),
    ("{total: 0}", "peak", "task.durations.total", "must be > 0 s"),
    ("{total: 6, split: [0.5, 0.5]}", "peak", "task.durations.split", "expected 3 fractions"),
    ("{total: 6, split: [0.5, 0.6, 0.1]}", "peak", "task.durations.split", "sum to 1"),
    ("{total: 6, split: [0.5, -0.1, 0.6]}", "peak", "task.durations.split[1]", "> 0"),
    ("{total: 6, split: odd}", "peak", "task.durations.split", "'even', 'free'"),
    ("{total: 6, splt: even}", "peak", "task.durations.splt", "did you mean 'split'"),
    ("{total: 6}", "time", "objective", "needs a free total"),
    ("{total: {min: 1, max: 3}, min_segment: 2}", "time", "task.durations.min_segment", "6 s"),
    ("{total: 6, split: free}", "peak", "task.durations.split", "add objective time"),
    ("{total: {min: 1, max: 3}}", "[peak, base-moment, time]", "objective", "one jerk"),
    ("{total: {min: 1, max: 3}, points: 1}", "time", "task.durations.points", "2"),
]


@pytest.mark.parametrize(("durations", "objective", "field", "word"), BAD)
def test_bad_free_durations_are_one_line_naming_the_field_and_exit_2(
    tmp_path: Path, runner: CliRunner, durations: str, objective: str, field: str, word: str
) -> None:
    problem = _write(tmp_path, durations, objective)
    result = runner.invoke(app, ["validate", str(problem)])
    assert result.exit_code == 2, result.output
    message = result.stderr.strip()
    assert "Traceback" not in result.output and len(message.splitlines()) == 1, message
    assert str(problem) in message and f": {field}: " in message, message
    assert word in message, message
