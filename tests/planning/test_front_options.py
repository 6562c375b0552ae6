"""A front honours solve's options as one objective does, or refuses them with exit 2."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from jerkplan.api import Problem, SolveOutcome, load_problem, solve
from jerkplan.cli.app import app
from jerkplan.errors import InputError
from tests.support.problem_files import ROOT

TRADEOFF = ROOT / "configs" / "planar2dof-tradeoff.yaml"
SMALL = ("ga.population=20", "ga.generations=400")

pytestmark = pytest.mark.slow


def _front(problem: Problem, **options: Any) -> SolveOutcome:
    """The outcome of ``jerkplan.solve``, holding a front (its solution is the knee)."""
    solution = solve(problem, **options)
    assert solution.outcome is not None and solution.outcome.front is not None
    assert solution.knee == solution.outcome.front.knee
    return solution.outcome


def _problem(*texts: str) -> Problem:
    return load_problem(TRADEOFF, (*SMALL, *texts))


@pytest.mark.parametrize("cap", [150, 400])
def test_max_evaluations_bounds_seeding_front_run_and_polish(cap: int) -> None:
    outcome = _front(_problem(), max_evaluations=cap)
    assert outcome.ga is not None and outcome.ga.stop_reason == "max-evaluations"
    assert outcome.evaluations <= cap


def test_a_passed_time_limit_stops_the_front_run_at_its_first_population() -> None:
    outcome = _front(_problem(), time_limit=0.0)
    assert outcome.ga is not None and outcome.ga.stop_reason == "time-limit"
    assert outcome.ga.generations_run == 1


def test_force_search_leaves_the_lp_optimum_out_of_the_seeds() -> None:
    helped = _front(_problem(), max_evaluations=150)
    forced = _front(_problem(), max_evaluations=150, force_search=True)
    assert helped.front is not None and forced.front is not None
    assert any("LP optimum" in s for s in helped.front.seeded)
    assert not any("LP optimum" in s for s in forced.front.seeded)


@pytest.mark.parametrize("field", ["target", "target_gap"])
def test_a_front_refuses_a_scalar_target_naming_the_field(field: str) -> None:
    with pytest.raises(InputError, match="front has no single objective") as info:
        _problem(f"ga.{field}=0.01")
    assert info.value.field is not None and f"ga.{field}" in info.value.field


def test_the_cli_passes_the_stop_options_to_a_front(tmp_path: Path) -> None:
    out = tmp_path / "front.csv"
    args = ["solve", str(TRADEOFF), "-o", str(out), "--quiet", "--max-evaluations", "150"]
    result = CliRunner().invoke(app, [*args, *(f"--set={s}" for s in SMALL)])
    assert result.exit_code in (0, 3), result.output
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["ga"]["stop_reason"] == "max-evaluations"
    assert summary["ga"]["evaluations"] <= 150
    bad = CliRunner().invoke(app, [*args, "--set", "ga.target=1"])
    assert bad.exit_code == 2
