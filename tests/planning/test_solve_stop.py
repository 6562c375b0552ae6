"""The solve's stop rules, its start from the restored LP optimum, and its warm start."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.limits import FEASIBILITY_TOLERANCE, LimitSet, Peaks
from jerkplan.output.result_parts import ga_block, solve_parts
from jerkplan.planning.solve import SolveOptions, solve_problem
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.objectives import objective_values
from tests.support.problem_files import PAPER_LIMITS, paper_task

"""The limits of configs/planar2dof.yaml: the LP optimum breaks the torque limit."""


def _problem(tmp_path: Path, ga: str, limits: str = PAPER_LIMITS) -> Problem:
    path = tmp_path / "problem.yaml"
    path.write_text(paper_task(limits, ga=ga))
    return load_problem(path)


def _judged(problem: Problem, x: FloatArray) -> tuple[float, float]:
    """(objective, largest normalised violation) of ``x``, judged independently of solve."""
    limit_set = LimitSet(problem, Peaks())
    violation = float(limit_set.violations(limit_set.motion(x[None, :])).max())
    objective = float(objective_values(problem.spline, x[None, :], problem.objective)[0])
    return objective, violation


@pytest.mark.slow
def test_the_restored_lp_optimum_seeds_the_search_and_stall_stops_it(tmp_path: Path) -> None:
    problem = _problem(
        tmp_path, "  population: 10\n  generations: 100000\n  stall_generations: 8\n"
    )
    outcome = solve_problem(problem, SolveOptions(prove=False))  # no proven-gap stop
    assert outcome.restoration is not None and outcome.restoration.feasible
    assert outcome.start is not None and outcome.start.feasible
    assert outcome.ga is not None and outcome.stop_reason == "stall"
    # stall: 8 generations after the last significant improvement, far before 100000
    assert 9 <= outcome.ga.generations_run < 200
    objective, violation = _judged(problem, outcome.x)
    assert violation <= FEASIBILITY_TOLERANCE
    # never worse than the polished start (the GA was seeded with it)
    assert objective <= outcome.start.objective_after * (1 + 1e-14)  # batch round-off
    # the incumbent trace only improves, and ends at the answer
    values = [(i.violation, i.objective) for i in outcome.trace]
    assert values == sorted(values, reverse=True)
    assert outcome.trace[-1].objective == pytest.approx(objective, rel=1e-15)
    assert outcome.evaluations == outcome.trace[-1].evaluations or outcome.evaluations > 0


@pytest.mark.slow
def test_max_evaluations_is_never_exceeded(tmp_path: Path) -> None:
    # no stall rule, no tree: the budget, not the GA's stagnation or a proof, must stop the run
    problem = _problem(
        tmp_path, "  population: 20\n  generations: 100000\n  stall_generations: null\n"
    )
    for budget in (400, 2500):
        outcome = solve_problem(problem, SolveOptions(max_evaluations=budget, prove=False))
        assert outcome.stop_reason == "max-evaluations"
        assert outcome.evaluations <= budget
        assert _judged(problem, outcome.x)[1] <= FEASIBILITY_TOLERANCE or budget == 400


def test_a_time_limit_of_zero_stops_at_once_with_the_best_so_far(tmp_path: Path) -> None:
    problem = _problem(tmp_path, "  population: 20\n  generations: 100000\n")
    started = time.perf_counter()
    outcome = solve_problem(problem, SolveOptions(time_limit=0.0))
    assert time.perf_counter() - started < 30
    assert outcome.stop_reason == "time-limit" and outcome.ga is None
    assert ga_block(outcome).stop_reason == "time-limit"


@pytest.mark.slow
def test_the_target_gap_skips_the_search_when_the_start_is_close_enough(tmp_path: Path) -> None:
    # the paper task's optimum 2.5083 is 2.4 % above its LP bound 2.4486
    wide = _problem(tmp_path, "  population: 10\n  generations: 50\n  target_gap: 0.05\n")
    outcome = solve_problem(wide, SolveOptions())
    assert outcome.stop_reason == "target-gap" and outcome.ga is None
    objective, violation = _judged(wide, outcome.x)
    assert outcome.bound.value is not None and violation <= FEASIBILITY_TOLERANCE
    assert objective <= outcome.bound.value * 1.05
    narrow = _problem(tmp_path, "  population: 10\n  generations: 5\n  target_gap: 0.001\n")
    assert solve_problem(narrow, SolveOptions(prove=False)).stop_reason == "generations"


@pytest.mark.slow
def test_same_seed_same_result_with_the_stop_rules_on(tmp_path: Path) -> None:
    problem = _problem(tmp_path, "  population: 10\n  generations: 40\n  stall_generations: 5\n")
    first, second = (solve_problem(problem, SolveOptions(seed=4)) for _ in range(2))
    assert np.array_equal(first.x, second.x)
    assert ga_block(first) == ga_block(second)
    assert solve_parts(first, problem) == solve_parts(second, problem)


@pytest.mark.slow
def test_a_knots_file_warm_starts_the_solve(tmp_path: Path) -> None:
    problem_path = tmp_path / "problem.yaml"
    problem_path.write_text(paper_task(PAPER_LIMITS, ga="  population: 10\n  generations: 3\n"))
    runner = CliRunner()
    first = tmp_path / "first.csv"
    result = runner.invoke(app, ["solve", str(problem_path), "-o", str(first), "-q"])
    assert result.exit_code == 0, result.output
    warm = tmp_path / "warm.csv"
    result = runner.invoke(
        app,
        [
            "solve",
            str(problem_path),
            "-o",
            str(warm),
            "-q",
            "--knots",
            str(first.with_suffix(".json")),
        ],
    )
    assert result.exit_code == 0, result.output
    before = json.loads(first.with_suffix(".json").read_text())
    after = json.loads(warm.with_suffix(".json").read_text())
    assert after["objective"]["value"] <= before["objective"]["value"]
    assert after["status"] == "feasible"
    # a bad knots file: one line, exit 2, nothing written
    bad = tmp_path / "bad.yaml"
    bad.write_text("q: [[1, 2]]\nv: [[0, 0], [0, 0]]\n")
    out = tmp_path / "never.csv"
    result = runner.invoke(app, ["solve", str(problem_path), "-o", str(out), "--knots", str(bad)])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert str(bad) in result.stderr and not out.exists()


@pytest.mark.slow
def test_an_infeasible_result_names_the_broken_limits_in_result_json(tmp_path: Path) -> None:
    limits = "  v: 1.2\n  a: 1.0\n  tau: 0.05\n"  # 0.05 N m cannot move the arm in 6 s
    problem_path = tmp_path / "weak.yaml"
    problem_path.write_text(paper_task(limits, ga="  population: 10\n  generations: 4\n"))
    out = tmp_path / "weak.csv"
    result = CliRunner().invoke(app, ["solve", str(problem_path), "-o", str(out), "-q"])
    assert result.exit_code == 3
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["status"] == "infeasible"
    broken = summary["infeasible_limits"]
    assert broken[0]["kind"] == "tau" and broken[0]["violation"] > 0.0
    # the same numbers as the limits block: the excess is minus the worst margin
    assert broken[0]["excess"] == pytest.approx(-summary["limits"]["tau"]["worst_margin"])
    assert broken[0]["violation"] == pytest.approx(summary["limits"]["tau"]["violation"])
    assert "tau" in result.stderr
