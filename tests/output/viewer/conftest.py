"""Results to view: the LP optimum (`jerkplan bound -o`, seconds to compute) of the planar
task (a free-floating base that turns about z only), the UR5 on its spacecraft (free-floating
in 3-D; its URDF has visual meshes), the Panda on its spacecraft (meshes too, two joints
locked) and the UR5 on a fixed base."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from tests.support.problem_files import ROOT

CASES = {
    "planar": ("configs/planar2dof.yaml", ()),
    "panda": ("configs/panda-spacecraft.yaml", ()),
    "ur5": ("configs/ur5-spacecraft.yaml", ()),
    "ur5-fixed": ("configs/ur5-spacecraft.yaml", ("--set", "robot.base=fixed")),
}


def bound(case: str, folder: Path) -> Path:
    """The CSV of ``jerkplan bound -o`` of one case in ``folder`` (its result.json beside)."""
    config, extra = CASES[case]
    out = folder / f"{case}.csv"
    args = ["bound", str(ROOT / config), *extra, "-o", str(out), "--quiet"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="session", params=sorted(CASES))
def view_result(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One case's result CSV (read it, never change it)."""
    return bound(str(request.param), tmp_path_factory.mktemp(f"view-{request.param}"))


@pytest.fixture(scope="session")
def ur5_result(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The free-floating UR5's result CSV (read it, never change it)."""
    return bound("ur5", tmp_path_factory.mktemp("view-ur5-only"))


@pytest.fixture(scope="session", params=["panda", "ur5"])
def mesh_result(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The result CSV of a robot drawn with its URDF's visual meshes (read it, never change
    it)."""
    return bound(str(request.param), tmp_path_factory.mktemp(f"view-mesh-{request.param}"))
