"""The end-effector path figure marks the inertial targets of the result's problem."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jerkplan import api
from jerkplan.output.plots.targets import marked_targets
from jerkplan.trajectory.baseline import baseline_knots

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_the_goal_and_a_cartesian_via_are_marked_and_a_joint_goal_has_none(
    tmp_path: Path,
) -> None:
    text = (ROOT / "configs" / "planar2dof-reach.yaml").read_text()
    text = text.replace("../robots/", f"{ROOT / 'robots'}/").replace(
        "  knots: 2\n",
        "  knots: 2\n  via:\n    - {time: 4.0, end_effector: {position: [1.5, 1.3],"
        " tolerance: {position: 0.002}}}\n",
    )
    path = tmp_path / "reach.yaml"
    path.write_text(text)
    problem = api.load_problem(path)
    written = api.evaluate(problem, baseline_knots(problem.spline)).write(tmp_path / "r.csv")
    targets = marked_targets(api.read_result(written.csv_path))
    assert [t.label for t in targets] == ["goal target", "via target at 4 s"]
    np.testing.assert_array_equal(targets[0].position, [0.84913, 1.31614, 0.0])
    assert targets[0].tolerance == 1e-4 and targets[1].tolerance == 0.002
    figures = api.plot(written.csv_path, tmp_path / "figures")
    assert any(p.name.endswith("end_effector_path.png") for p in figures.written)

    joint = api.load_problem(ROOT / "configs" / "planar2dof.yaml")
    plain = api.evaluate(joint, baseline_knots(joint.spline)).write(tmp_path / "j.csv")
    assert marked_targets(api.read_result(plain.csv_path)) == []
