"""The clearance limit end to end: validate lists its pairs and exclusions, evaluate judges
a motion that crosses a keep-out zone, solve finds one that keeps clear of it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.problem.loader import load_problem

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "ur5-spacecraft-clearance.yaml"


def test_validate_lists_pairs_and_exclusions(runner: CliRunner) -> None:
    result = runner.invoke(app, ["validate", str(CONFIG)], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert "clearance" in result.output
    assert "wrist_2_link_0-ee_link_0 left out: touching" in result.output
    assert "ee_link_0-antenna-feed" in result.output


def test_a_robot_without_geometry_or_radius_is_exit_2(runner: CliRunner, tmp_path: Path) -> None:
    urdf = Path(__file__).resolve().parents[2] / "robots" / "planar2dof.urdf"
    text = (Path(__file__).resolve().parents[2] / "configs" / "planar2dof.yaml").read_text()
    path = tmp_path / "planar.yaml"
    path.write_text(text.replace("../robots/planar2dof.urdf", str(urdf)))
    result = runner.invoke(app, ["validate", str(path), "--set", "limits.clearance=0.01"])
    assert result.exit_code == 2
    assert "robot.link_radius" in result.output and "Traceback" not in result.output


def _straight_knots(path: Path) -> Path:
    """The baseline's knots of the problem (straight line, mean speed) as a knots file."""
    from jerkplan.trajectory.baseline import baseline_knots

    problem = load_problem(CONFIG)
    x = baseline_knots(problem.spline)
    m, n = problem.spline.n_knots, problem.spline.n_joints
    knots = x.reshape(2, m, n)
    out = path / "knots.yaml"
    out.write_text(yaml.safe_dump({"q": knots[0].tolist(), "v": knots[1].tolist()}))
    return out


def test_evaluate_names_the_zone_the_motion_crosses(runner: CliRunner, tmp_path: Path) -> None:
    knots = _straight_knots(tmp_path)
    out = tmp_path / "r.csv"
    result = runner.invoke(
        app, ["evaluate", str(CONFIG), "--knots", str(knots), "-o", str(out), "--no-plots"]
    )
    assert result.exit_code == 3, result.output
    data = json.loads(out.with_suffix(".json").read_text())
    clearance = data["limits"]["clearance"]
    assert clearance["violated"]
    zones = [p for p in clearance["pairs"] if p["category"] == "zones"]
    assert zones and zones[0]["second"] == "antenna-feed" and zones[0]["distance"] < 0.02
    assert data["config"]["zones"][0]["name"] == "antenna-feed"


@pytest.mark.slow
def test_solve_keeps_clear_at_every_scanned_instant(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "r.csv"
    result = runner.invoke(
        app,
        ["solve", str(CONFIG), "-o", str(out), "--no-plots", "--quiet", "--generations", "40"],
    )
    assert result.exit_code == 0, result.output
    data = json.loads(out.with_suffix(".json").read_text())
    # met by the report's rule: a normalised violation of at most 1e-9 is round-off on a
    # limit the optimum touches (-9.4e-12 m seen with the oldest allowed versions)
    clearance = data["limits"]["clearance"]
    assert not clearance["violated"] and clearance["worst_margin"] >= -1e-9
    problem = load_problem(CONFIG)
    geometry = problem.clearance
    assert geometry is not None
    x = np.concatenate([np.ravel(data["knots"]["q"]), np.ravel(data["knots"]["v"])])
    times = np.arange(0.0, problem.spline.knot_times[-1], 0.01)
    d, _, _ = geometry.distances(problem.spline.evaluate(x, times, 0))
    required = np.asarray(problem.limits.clearance)[geometry.category]
    assert np.all(d >= required - 1e-6)
