"""``--json`` on validate, bound, robots, solve and evaluate: one JSON document on stdout that
agrees with the files and the API; tables on a pipe are not cut to 80 columns."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from jerkplan.api import load_problem, lower_bound
from jerkplan.cli.app import app
from jerkplan.robot.catalog import list_robots
from tests.support.problem_files import KNOTS, URDF, paper_task

PROBLEM = paper_task(
    '  q: {lower: "-2*pi", upper: "2*pi"}\n  v: 1.2\n  a: 1.0\n  tau: 3.0\n',
    ga="  population: 10\n  generations: 3\n",
)


@pytest.fixture()
def problem_file(tmp_path: Path) -> Path:
    path = tmp_path / "problem.yaml"
    path.write_text(PROBLEM)
    return path


def test_validate_json_is_the_config_the_api_resolves(
    problem_file: Path, runner: CliRunner
) -> None:
    result = runner.invoke(app, ["validate", str(problem_file), "--json", "--set", "ga.seed=4"])
    assert result.exit_code == 0, result.output
    expected = load_problem(problem_file, ["ga.seed=4"]).config
    assert json.loads(result.stdout) == json.loads(json.dumps(expected))


@pytest.mark.parametrize("command", ["solve", "evaluate"])
def test_solve_and_evaluate_json_agree_with_result_json(
    problem_file: Path, tmp_path: Path, runner: CliRunner, command: str
) -> None:
    out = tmp_path / "out" / "result.csv"
    extra = ["--knots", str(KNOTS)] if command == "evaluate" else []
    result = runner.invoke(
        app,
        [command, str(problem_file), "-o", str(out), "--json", "--set", "limits.tau=2.5", *extra],
    )
    document = json.loads(result.stdout)  # stdout is the document alone
    on_disk = json.loads(out.with_suffix(".json").read_text())
    assert (
        result.exit_code == document["exit_code"] == (0 if on_disk["status"] == "feasible" else 3)
    )
    assert document["status"] == on_disk["status"]
    assert document["objective"] == on_disk["objective"]
    assert document["lower_bound"] == on_disk["lower_bound"]
    assert document["overrides"] == {"limits.tau": 2.5} == on_disk["overrides"]
    assert document["files"] == {"csv": str(out), "json": str(out.with_suffix(".json"))}
    assert set(document["limits"]) == set(on_disk["limits"])
    assert document["seed"] == (1 if command == "solve" else None)


def test_bound_json_is_the_api_bound(problem_file: Path, runner: CliRunner) -> None:
    result = runner.invoke(app, ["bound", str(problem_file), "--json"])
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    expected = lower_bound(load_problem(problem_file))
    assert document["lower_bound"] == expected.value
    assert len(document["knots"]["q"]) == 2 and len(document["knots"]["q"][0]) == 2
    quiet = runner.invoke(app, ["bound", str(problem_file), "--quiet"])
    assert quiet.exit_code == 0 and quiet.stdout.startswith("lower bound ")
    assert "knots attaining" not in quiet.stdout


def test_robots_json_and_an_uncut_table_on_a_pipe(runner: CliRunner) -> None:
    result = runner.invoke(app, ["robots", "--json"])
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    assert [r["name"] for r in document] == [e.name for e in list_robots()]
    table = runner.invoke(app, ["robots"])
    assert table.exit_code == 0
    lines = table.stdout.splitlines()
    # the whole path and the longest name each stand on one line (no 80-column cut, no "…")
    assert any(f"urdf: {URDF}" in line for line in lines), table.stdout
    assert any("double_pendulum_continuous " in line for line in lines)
    assert "…" not in table.stdout
