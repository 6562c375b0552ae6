"""The certified bound is below every search result; polish never loses; plot from the CLI."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.planning.solve import SolveOptions, SolveOutcome, solve_problem
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem
from jerkplan.trajectory.objectives import objective_values
from tests.support.problem_files import KNOTS, PAPER_LIMITS, paper_task

LIMITS = {
    "paper limits": PAPER_LIMITS,
    "kinematic": "  v: 1.5\n  a: 2.0\n  tau: 1000.0\n",
    "tight acceleration": "  v: 1.2\n  a: 0.8\n  tau: 4.0\n",
}


@pytest.mark.slow
@pytest.mark.parametrize("limits", list(LIMITS), ids=list(LIMITS))
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_bound_is_below_ga_and_polish_and_polish_never_worsens(
    tmp_path: Path, limits: str, seed: int
) -> None:
    path = tmp_path / "problem.yaml"
    path.write_text(paper_task(LIMITS[limits], ga="  population: 16\n  generations: 15\n"))
    problem = load_problem(path)
    outcome = solve_problem(problem, SolveOptions(seed=seed, force_search=True))
    assert outcome.bound.status == "optimal" and outcome.bound.value is not None
    bound = outcome.bound.value
    assert outcome.ga is not None and outcome.polished is not None
    # A bound of the relaxation holds for anything feasible; 1e-9 relative is LP round-off.
    if outcome.ga.feasible:
        assert outcome.ga.best_objective >= bound * (1 - 1e-9)
    assert outcome.polished.objective_after <= outcome.polished.objective_before
    final = objective_values(problem.spline, outcome.x, problem.objective)[0]
    assert final <= outcome.ga.best_objective or not outcome.ga.feasible
    if outcome.certified:
        assert final == pytest.approx(bound, rel=1e-9)


def test_plot_on_a_file_that_is_not_a_jerkplan_csv_is_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "notes.csv"
    bad.write_text("a,b\n1,2\n")
    result = CliRunner().invoke(app, ["plot", str(bad), "-o", str(tmp_path / "figs")])
    assert result.exit_code == 2
    assert str(bad) in result.stderr and "Traceback" not in result.output
    assert not (tmp_path / "figs").exists() or not any((tmp_path / "figs").iterdir())


@pytest.mark.slow
def test_evaluate_plots_calls_the_same_figures(tmp_path: Path) -> None:
    problem = tmp_path / "problem.yaml"
    problem.write_text(paper_task("  v: 1.2\n"))
    out = tmp_path / "paper.csv"
    result = CliRunner().invoke(
        app, ["evaluate", str(problem), "--knots", str(KNOTS), "-o", str(out), "--plots"]
    )
    assert result.exit_code == 3, result.output  # the paper's knots break |v| <= 1.2
    assert (tmp_path / "paper-overview.png").stat().st_size > 10_000
    assert "skipped ga_convergence" in result.output  # no GA history in an evaluation


def _interrupted_at(
    stage: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> tuple[Problem, SolveOutcome]:
    """Solve the paper task (LP optimum breaks tau) with Ctrl-C raised in ``stage``."""
    import jerkplan.planning.solve as solve_module

    def interrupt(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    path = tmp_path / "problem.yaml"
    path.write_text(paper_task(LIMITS["paper limits"]))  # not certified: the GA must run
    monkeypatch.setattr(solve_module, stage, interrupt)
    problem = load_problem(path)
    return problem, solve_problem(problem, SolveOptions())


def test_ctrl_c_before_the_bound_gives_the_baseline_marked_interrupted(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from jerkplan.trajectory.baseline import baseline_knots

    problem, outcome = _interrupted_at("kinematic_bound", tmp_path, monkeypatch)
    assert outcome.interrupted and outcome.ga is None and outcome.source == "baseline"
    assert (outcome.x == baseline_knots(problem.spline)).all()
    assert outcome.stop_reason == "interrupted"


@pytest.mark.slow
def test_ctrl_c_before_the_ga_keeps_the_polished_start_marked_interrupted(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _, outcome = _interrupted_at("run_ga", tmp_path, monkeypatch)
    assert outcome.interrupted and outcome.ga is None and outcome.stop_reason == "interrupted"
    # the restored and polished LP optimum was already there: it is the best so far
    assert outcome.source == "polish" and outcome.start is not None and outcome.start.feasible
    assert np.array_equal(outcome.x, outcome.start.x)
