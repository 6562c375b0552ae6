"""``evaluate`` of a problem with the ``time`` objective judges the knots at the durations
they were planned at: evaluating a solve's files reproduces its objective and margins."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from jerkplan import api
from jerkplan.cli.app import app
from jerkplan.planning.durations import at_durations
from jerkplan.planning.report import build_report
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem
from tests.support.problem_files import paper_task

KINEMATIC = "  v: 1.2\n  a: 1.0\n  tau: none\n"
GA = "  population: 10\n  generations: 3\n"
FREE_SPLIT = "{total: {min: 2, max: 8}, split: free, min_segment: 0.2}"
RELATIVE = 1e-12
"""The evaluation repeats the solve's own arithmetic on the same numbers (result.json holds
them exactly): only the total, re-summed from the durations, may differ, by round-off."""


def _write(tmp_path: Path, durations: str, objective: str, name: str) -> Path:
    text = paper_task(KINEMATIC, GA).replace("durations: [2, 2, 2]", f"durations: {durations}")
    path = tmp_path / name
    path.write_text(text.replace("knots: 2", "knots: 1") + f"objective: {objective}\n")
    return path


def _run(runner: CliRunner, *arguments: str) -> Any:
    return runner.invoke(app, [*arguments, "--no-plots", "-q"])


@pytest.fixture
def solved(tmp_path: Path, runner: CliRunner) -> tuple[Path, Path]:
    """(config, result.json) of a solve of the paper's task with one knot and a free split."""
    config = _write(tmp_path, FREE_SPLIT, "time", "free.yaml")
    out = tmp_path / "solved.csv"
    result = _run(runner, "solve", str(config), "-o", str(out))
    assert result.exit_code == 0, result.output
    return config, out.with_suffix(".json")


def _margins(document: dict[str, Any]) -> dict[str, float]:
    return {name: entry["worst_margin"] for name, entry in document["limits"].items()}


def test_evaluating_a_free_split_solve_reproduces_its_objective_and_margins(
    solved: tuple[Path, Path], runner: CliRunner, tmp_path: Path
) -> None:
    config, written = solved
    out = tmp_path / "again.csv"
    result = _run(runner, "evaluate", str(config), "--knots", str(written), "-o", str(out))
    assert result.exit_code == 0, result.output
    before = json.loads(written.read_text())
    after = json.loads(out.with_suffix(".json").read_text())
    assert after["objective"]["kind"] == before["objective"]["kind"] == "time"
    assert after["objective"]["value"] == pytest.approx(before["objective"]["value"], rel=RELATIVE)
    tie, tie_before = after["time"]["tie_breaker"], before["time"]["tie_breaker"]
    assert tie["value"] == pytest.approx(tie_before["value"], rel=RELATIVE)
    assert after["time"]["durations"] == before["time"]["durations"]
    assert after["status"] == before["status"] == "feasible"
    assert _margins(after) == pytest.approx(_margins(before), rel=RELATIVE, abs=1e-15)
    # the solve's split is not even, so the problem's nominal durations judge another motion
    problem = load_problem(config)
    durations = np.array(before["config"]["task"]["durations"])
    assert np.ptp(durations) > 0.05 * durations.sum()
    x = np.concatenate([np.ravel(before["knots"]["q"]), np.ravel(before["knots"]["v"])])
    nominal = build_report(at_durations(problem, problem.spline.durations), x).objective
    assert abs(nominal / tie["value"] - 1.0) > 1e-3


def test_the_api_takes_the_knots_durations_from_the_file_or_as_given(
    solved: tuple[Path, Path],
) -> None:
    config, written = solved
    problem = api.load_problem(config)
    before = json.loads(written.read_text())
    from_file = api.evaluate(problem, written)
    x = from_file.x
    durations = np.array(before["config"]["task"]["durations"])
    given = api.evaluate(problem, x, durations=durations)
    assert given.objective == from_file.objective
    np.testing.assert_array_equal(given.problem.spline.durations, durations)
    with pytest.raises(ValueError, match="durations"):
        api.evaluate(problem, x)  # an array alone says nothing of its durations


def test_a_result_at_other_durations_than_a_fixed_problem_s_is_refused(
    solved: tuple[Path, Path], runner: CliRunner, tmp_path: Path
) -> None:
    _, written = solved
    fixed = _write(tmp_path, "[2, 2]", "segment-peak-sum", "fixed.yaml")
    out = tmp_path / "refused.csv"
    result = runner.invoke(app, ["evaluate", str(fixed), "--knots", str(written), "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert "knots.time" in result.output and str(written.name) in result.output
    assert not out.exists()


def test_free_durations_need_knots_that_record_theirs(
    solved: tuple[Path, Path], runner: CliRunner, tmp_path: Path
) -> None:
    config, written = solved
    plain = tmp_path / "plain.yaml"
    before = json.loads(written.read_text())
    plain.write_text(json.dumps({"q": before["knots"]["q"], "v": before["knots"]["v"]}))
    out = tmp_path / "plain.csv"
    result = runner.invoke(app, ["evaluate", str(config), "--knots", str(plain), "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert "task.durations" in result.output
    # an even split cannot take the free split's durations
    even = _write(tmp_path, "{total: {min: 2, max: 8}, split: even}", "time", "even.yaml")
    result = runner.invoke(app, ["evaluate", str(even), "--knots", str(written), "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert "config.task.durations" in result.output and "split" in result.output


def test_a_jerk_time_front_point_is_judged_at_its_own_total(
    tmp_path: Path, runner: CliRunner
) -> None:
    durations = "{total: {min: 2, max: 8}, split: even, points: 4}"
    config = _write(tmp_path, durations, "[segment-peak-sum, time]", "front.yaml")
    out = tmp_path / "front.csv"
    assert _run(runner, "solve", str(config), "-o", str(out)).exit_code == 0
    rows = list(csv.DictReader((tmp_path / "front-front.csv").open()))
    assert len(rows) >= 3
    problem: Problem = api.load_problem(config)
    for row in rows:
        picked = tmp_path / f"pick{row['point']}.csv"
        front = str(tmp_path / "front-front.csv")
        result = _run(
            runner, "evaluate", str(config), "--front", front, "--pick", row["point"],
            "-o", str(picked),
        )  # fmt: skip
        assert result.exit_code == 0, result.output
        document = json.loads(picked.with_suffix(".json").read_text())
        assert document["objective"]["value"] == pytest.approx(float(row["time"]), rel=RELATIVE)
        jerk = document["time"]["tie_breaker"]["value"]
        assert jerk == pytest.approx(float(row["segment-peak-sum"]), rel=RELATIVE)
        assert document["status"] == "feasible"
    # the API on the solution in memory gives the same point
    solution = api.solve(problem)
    assert solution.front is not None
    last = solution.front.x.shape[0] - 1
    point = api.evaluate(solution.problem, front=solution, pick=last)
    jerk_column, time_column = solution.front.objectives[last]
    assert point.problem.spline.durations.sum() == pytest.approx(time_column, rel=RELATIVE)
    assert point.objective == pytest.approx(jerk_column, rel=RELATIVE)
