"""A jerk-time front's figures: jerk against duration, and each end drawn at its own total."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.output.front_figures import (
    attitude_series,
    end_result,
    front_motion_figure,
    front_picture,
)
from jerkplan.output.front_reader import read_front_result
from jerkplan.output.result_reader import read_result
from tests.support.problem_files import paper_task

pytestmark = pytest.mark.slow  # a front of several solves, its figures drawn

DURATIONS = "{total: {min: 2, max: 8}, split: even, points: 4}"


@pytest.fixture(scope="module")
def solved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder of a jerk-time front of the paper's task (kinematic limits), with --plots."""
    folder = tmp_path_factory.mktemp("time-front")
    text = paper_task("  v: 1.2\n  a: 1.0\n  tau: none\n", "  population: 10\n  generations: 3\n")
    config = folder / "front.yaml"
    config.write_text(
        text.replace("durations: [2, 2, 2]", f"durations: {DURATIONS}")
        + "objective: [segment-peak-sum, time]\n"
    )
    run = CliRunner().invoke(app, ["solve", str(config), "-o", str(folder / "r.csv"), "--plots"])
    assert run.exit_code == 0, run.output
    return folder


def test_the_front_shows_jerk_against_duration(solved: Path) -> None:
    front = read_front_result(solved / "r-front.csv")
    picture = front_picture(front)
    assert picture.kinds == ("time", "segment-peak-sum")
    assert picture.units == ("s", "rad/s^3")
    with (solved / "r-front.csv").open() as file:
        rows = list(csv.DictReader(file))
    np.testing.assert_array_equal(
        picture.objectives, [[float(r["time"]), float(r["segment-peak-sum"])] for r in rows]
    )
    # the ends follow their objectives: the shortest total, the least jerk
    assert picture.ends[0] == int(np.argmin(picture.objectives[:, 0]))
    assert picture.ends[1] == int(np.argmin(picture.objectives[:, 1]))
    assert (solved / "r-front.png").exists() and (solved / "r-front-motion.png").exists()


def test_each_end_runs_over_its_own_total_through_its_own_knots(solved: Path) -> None:
    front = read_front_result(solved / "r-front.csv")
    with (solved / "r-front.csv").open() as file:
        rows = list(csv.DictReader(file))
    written = read_result(solved / "r.csv")
    joints = written.joint_names
    goal = written.q[-1]
    for row in range(front.size):
        trajectory = end_result(front, row)
        total = float(rows[row]["time"])
        # result.json's durations are the knee's; a point's are its total times the split
        assert trajectory.time[-1] == pytest.approx(total, rel=1e-12)
        boundaries = np.flatnonzero(np.diff(trajectory.segment)) + 1
        np.testing.assert_allclose(trajectory.time[boundaries], total * np.array([1, 2]) / 3)
        expected = [[float(rows[row][f"q{k}_{j}"]) for j in joints] for k in (1, 2)]
        np.testing.assert_allclose(trajectory.q[boundaries], expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(trajectory.q[-1], goal, rtol=0, atol=1e-12)
    # the knee is the picked point: bit for bit what the solve wrote
    knee = end_result(front, front.block.knee)
    for name in ("time", "q", "qd", "qdd"):
        np.testing.assert_array_equal(getattr(knee, name), getattr(written, name), name)
    # the strip of base turns spans the longest end
    figure = front_motion_figure(front)
    strips = [ax for ax in figure.axes if ax.get_xlabel() == "time [s]"]
    longest = max(float(r["time"]) for r in rows)
    assert strips and all(ax.get_xlim()[1] == pytest.approx(longest) for ax in strips)


def test_with_a_base_attitude_limit_the_front_shows_each_point_s_peak_attitude(
    solved: Path, tmp_path: Path
) -> None:
    assert attitude_series(read_front_result(solved / "r-front.csv")) is None  # no limit
    for name in ("r-front.csv", "r.csv"):
        shutil.copy(solved / name, tmp_path / name)
    document = json.loads((solved / "r.json").read_text())
    document["config"]["limits"]["base_attitude"] = 2.0
    (tmp_path / "r.json").write_text(json.dumps(document))
    front = read_front_result(tmp_path / "r-front.csv")
    series = attitude_series(front)
    assert series is not None and series.limit == 2.0
    for row in range(front.size):
        # the rotation angle from the start attitude, from the quaternions: 2 acos |<q0, q>|
        quaternions = end_result(front, row).base_quaternion
        cosines = np.clip(np.abs(quaternions @ quaternions[0]), 0.0, 1.0)
        assert series.peaks[row] == pytest.approx(2 * np.arccos(cosines).max(), rel=1e-9)
    run = CliRunner().invoke(app, ["plot", str(tmp_path / "r-front.csv"), "-o", str(tmp_path)])
    assert run.exit_code == 0, run.output
    with Image.open(tmp_path / "r-front.png") as image:
        assert image.size == (1800, 675)  # the two panels; one panel is 1200 x 675
    with Image.open(solved / "r-front.png") as image:
        assert image.size == (1200, 675)
