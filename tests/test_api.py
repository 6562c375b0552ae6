"""The Python API gives what the command line gives, byte for byte."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import jerkplan
import jerkplan.api
from jerkplan.cli.app import app
from jerkplan.errors import InputError
from tests.support.problem_files import KNOTS, PAPER_LIMITS, paper_task

LIMITS = PAPER_LIMITS
"""The paper's limits: the torque binds, so the GA and the polish run."""

TIMING = ("wall_time_s",)


def _summary(path: Path) -> dict[str, object]:
    summary = json.loads(path.read_text())
    for key in TIMING:
        summary.pop(key, None)
    return summary


@pytest.mark.slow
def test_api_solve_writes_the_bytes_the_cli_writes(tmp_path: Path) -> None:
    config = tmp_path / "problem.yaml"
    config.write_text(paper_task(LIMITS, ga="  population: 12\n  generations: 6\n  seed: 4\n"))
    cli_csv = tmp_path / "cli" / "result.csv"
    result = CliRunner().invoke(app, ["solve", str(config), "-o", str(cli_csv), "--quiet"])
    assert result.exit_code in (0, 3), result.output

    problem = jerkplan.load_problem(config)
    solution = jerkplan.solve(problem)
    written = solution.write(tmp_path / "api" / "result.csv")
    assert written.csv_path.read_bytes() == cli_csv.read_bytes()
    assert _summary(written.json_path) == _summary(cli_csv.with_suffix(".json"))
    assert solution.status == json.loads(cli_csv.with_suffix(".json").read_text())["status"]


def test_api_evaluate_accepts_a_knots_file_or_an_array(tmp_path: Path) -> None:
    config = tmp_path / "problem.yaml"
    config.write_text(paper_task(LIMITS))
    problem = jerkplan.load_problem(config)
    from_file = jerkplan.evaluate(problem, KNOTS)
    from_array = jerkplan.evaluate(problem, from_file.x)
    assert np.array_equal(from_file.x, from_array.x)
    assert from_file.objective == from_array.objective
    assert from_file.status == "infeasible"  # the paper's knots break |v| <= 1.2
    bound = jerkplan.lower_bound(problem)
    assert bound.value is not None and bound.value <= from_file.objective


def _tradeoff(tmp_path: Path) -> Path:
    config = tmp_path / "tradeoff.yaml"
    ga = "  population: 12\n  generations: 4\n  seed: 2\n"
    config.write_text(paper_task(LIMITS, ga=ga) + "objective: [segment-peak-sum, base-attitude]\n")
    return config


@pytest.mark.slow
def test_api_solve_of_two_objectives_is_the_cli_front(tmp_path: Path) -> None:
    config = _tradeoff(tmp_path)
    cli_csv = tmp_path / "cli" / "t.csv"
    result = CliRunner().invoke(app, ["solve", str(config), "-o", str(cli_csv), "--quiet"])
    assert result.exit_code in (0, 3), result.output

    problem = jerkplan.load_problem(config)
    solution = jerkplan.solve(problem)
    front = solution.front
    assert front is not None and solution.knee == front.knee
    assert np.array_equal(solution.x, front.x[front.knee])
    assert front.objectives.shape == (front.x.shape[0], 2)
    written = solution.write(tmp_path / "api" / "t.csv")
    assert written.front_csv == tmp_path / "api" / "t-front.csv"
    assert written.front_csv.read_bytes() == (tmp_path / "cli" / "t-front.csv").read_bytes()
    assert written.csv_path.read_bytes() == cli_csv.read_bytes()
    assert _summary(written.json_path) == _summary(cli_csv.with_suffix(".json"))

    # a point of the front, in memory or from its CSV, as `evaluate --front FILE --pick K`
    last = front.x.shape[0] - 1
    in_memory = jerkplan.evaluate(problem, front=solution, pick=last)
    from_file = jerkplan.evaluate(problem, front=written.front_csv, pick=last)
    assert np.array_equal(in_memory.x, front.x[last]) and np.array_equal(from_file.x, in_memory.x)
    picked = tmp_path / "cli" / "pick.csv"
    args = ["evaluate", str(config), "--front", str(written.front_csv), "--pick", str(last)]
    result = CliRunner().invoke(app, [*args, "-o", str(picked), "--quiet"])
    assert result.exit_code in (0, 3), result.output
    assert in_memory.write(tmp_path / "api" / "pick.csv").csv_path.read_bytes() == (
        picked.read_bytes()
    )
    with pytest.raises(InputError, match="expected a point 0"):
        jerkplan.evaluate(problem, front=solution, pick=last + 1)

    # the 0.2 entry point still answers, with a warning, the same front
    with pytest.warns(DeprecationWarning, match="solve_front is deprecated"):
        old = jerkplan.api.solve_front(problem)
    assert np.array_equal(old.objectives, front.objectives)


def test_api_evaluate_takes_knots_or_a_front_point() -> None:
    problem = jerkplan.load_problem(Path(__file__).parents[1] / "configs" / "planar2dof.yaml")
    for bad in ({}, {"knots": KNOTS, "pick": 0}, {"front": KNOTS}):
        with pytest.raises(ValueError, match="give knots, or front and pick"):
            jerkplan.evaluate(problem, **bad)  # type: ignore[arg-type]
    single = jerkplan.evaluate(problem, KNOTS)
    with pytest.raises(ValueError, match="no front"):
        jerkplan.evaluate(problem, front=single, pick=0)
