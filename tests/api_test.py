"""The Python API gives what the command line gives, byte for byte."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

import jerkplan
from jerkplan.cli.app import app
from tests.problem_files import KNOTS, PAPER_LIMITS, paper_task

LIMITS = PAPER_LIMITS
"""The paper's limits: the torque binds, so the GA and the polish run."""

TIMING = ("wall_time_s",)


def _summary(path: Path) -> dict[str, object]:
    summary = json.loads(path.read_text())
    for key in TIMING:
        summary.pop(key, None)
    return summary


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
