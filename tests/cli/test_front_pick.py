"""`evaluate --front --pick` reports every objective of the picked point, as the front has it."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from typer.testing import CliRunner

from jerkplan.api import evaluate, load_problem
from jerkplan.cli.app import app
from tests.support.problem_files import ROOT

TRADEOFF = ROOT / "configs" / "planar2dof-tradeoff.yaml"


@pytest.mark.slow
def test_the_picked_point_reports_each_objective_of_its_front_row(tmp_path: Path) -> None:
    out = tmp_path / "r.csv"
    args = ["solve", str(TRADEOFF), "-o", str(out), "--population", "16", "--generations", "6"]
    assert CliRunner().invoke(app, [*args, "--quiet"]).exit_code in (0, 3)
    front = tmp_path / "r-front.csv"
    with front.open() as handle:
        rows = list(csv.DictReader(handle))
    last = rows[-1]
    picked = CliRunner().invoke(
        app,
        ["evaluate", str(TRADEOFF), "--front", str(front), "--pick", last["point"],
         "-o", str(tmp_path / "p.csv")],
    )  # fmt: skip
    assert picked.exit_code in (0, 3), picked.output
    # the table's row of the second objective, and the API's value: the front CSV's number
    assert f"base-attitude      │ {float(last['base-attitude']):.6g} rad" in picked.stdout
    solution = evaluate(load_problem(TRADEOFF), front=front, pick=int(last["point"]))
    values = solution.objective_values
    assert values["base-attitude"] == pytest.approx(float(last["base-attitude"]), rel=1e-12)
    assert values["segment-peak-sum"] == pytest.approx(float(last["segment-peak-sum"]), rel=1e-12)
