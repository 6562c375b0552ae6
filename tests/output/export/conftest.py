"""Results to export: the LP optimum (`jerkplan bound -o`), which touches its kinematic limits,
of the planar task and the UR5 example, with segment durations that put the knots off any
integer-rate grid."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from tests.support.problem_files import ROOT

CASES = {
    "planar": ("configs/planar2dof.yaml", "task.durations=[1.3, 2.9, 1.8]"),
    "ur5": ("configs/ur5-spacecraft.yaml", "task.durations=[2.7, 4.15, 3.05]"),
}


@pytest.fixture(scope="session", params=sorted(CASES))
def bound_result(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The CSV of ``jerkplan bound -o`` of one case (its result.json beside it)."""
    config, durations = CASES[request.param]
    out = tmp_path_factory.mktemp(f"export-{request.param}") / "lp.csv"
    args = ["bound", str(ROOT / config), "--set", durations, "-o", str(out), "--quiet"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return out
