"""The motion figure of a result with a clearance limit: stand-ins, zones and the closest pair.

The baseline of configs/ur5-spacecraft-clearance-inertial.yaml crosses its inertial zone, so
the figure must draw the zone where the file puts it and name the zone pair as the closest;
the closest pair's segment must join the two bodies' witness points, so its length is the
pair's distance (a penetration depth here) at that sample, with the base pose the CSV
records (integrated by the report, not by the clearance limit).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jerkplan.output.plots.clearance_drawing import ZONE_COLOR, clearance_scene
from jerkplan.output.plots.motion import motion_figure
from jerkplan.output.result_reader import read_result
from jerkplan.output.writer import write_trajectory
from jerkplan.problem.loader import load_problem
from jerkplan.trajectory.baseline import baseline_knots

CONFIG = Path(__file__).resolve().parents[3] / "configs" / "ur5-spacecraft-clearance-inertial.yaml"


@pytest.fixture(scope="module")
def result_csv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    problem = load_problem(CONFIG)
    folder = tmp_path_factory.mktemp("clearance")
    written = write_trajectory(
        problem, baseline_knots(problem.spline), folder / "result.csv", command="evaluate",
        started=0.0,
    )  # fmt: skip
    return written.csv_path


def test_figure_draws_the_zone_and_names_the_closest_pair(result_csv: Path) -> None:
    result = read_result(result_csv)
    figure = motion_figure(result)
    side = figure.axes[0]
    labels = [str(a.get_label()) for a in [*side.lines, *side.patches]]
    assert "keep-out zone (inertial)" in labels
    closest = [label for label in labels if label.startswith("closest:")]
    assert len(closest) == 1 and "client-antenna" in closest[0]
    zone = next(p for p in side.patches if p.get_label() == "keep-out zone (inertial)")
    vertices = zone.get_xy()
    centre, radius = np.array([0.27, 0.38]), 0.05  # x, z of the file's sphere
    np.testing.assert_allclose(np.linalg.norm(vertices - centre, axis=1), radius, atol=1e-9)
    assert zone.get_edgecolor()[:3] == pytest.approx(
        tuple(int(ZONE_COLOR[k : k + 2], 16) / 255 for k in (1, 3, 5))
    )


def test_closest_segment_joins_the_witness_points(result_csv: Path) -> None:
    result = read_result(result_csv)
    scene = clearance_scene(result)
    assert scene is not None
    zone = next(c for c in scene.closest if c.category == "zones")
    figure = motion_figure(result)
    side, top = figure.axes[0], figure.axes[1]
    line = next(x for x in side.lines if str(x.get_label()).startswith("closest:"))
    xz = np.column_stack(line.get_data())
    # the same segment on the top view: its x, y (the "x" markers' twin line comes after it)
    index = [str(x.get_label()) for x in side.lines].index(str(line.get_label()))
    xy = np.column_stack(top.lines[index].get_data())
    np.testing.assert_allclose(xz[:, 0], xy[:, 0], atol=1e-12)
    ends = np.column_stack([xz[:, 0], xy[:, 1], xz[:, 1]])  # (2, 3), inertial
    geometry = scene.geometry
    pair = geometry.names.index((zone.first, zone.second))
    sample = int(np.argmin(np.abs(result.time - zone.time)))
    base = (scene.rotation[sample][None], scene.position[sample][None])
    d, _, _ = geometry.distances(scene.q[sample][None], np.array([pair]), base=base)
    assert d[0] < 0.0  # the baseline crosses the zone
    assert np.linalg.norm(ends[1] - ends[0]) == pytest.approx(abs(float(d[0])), abs=1e-9)
