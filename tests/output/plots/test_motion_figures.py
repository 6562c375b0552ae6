"""The motion picture and its GIF: what is drawn is where the robot is.

The planar robot's drawn frames are checked against forward kinematics derived by hand, with
the base pose from momentum conservation worked out independently of jerkplan (base angle
from the zero-momentum rate of the hand-derived Lagrangian model in ``tests.support.robot_helpers``,
integrated by Simpson's rule on a fine grid; base position from the fixed system centre of
mass). The base box is checked against the inertia of point grids; the GIF by decoding it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image
from typer.testing import CliRunner

from jerkplan.batch.manifest import HEAD_COLUMNS
from jerkplan.cli.app import app
from jerkplan.output.plots import write_plots
from jerkplan.output.plots.animation import motion_gif_bytes, write_motion_gif
from jerkplan.output.plots.motion import (
    clip_note,
    default_instants,
    draw_motion,
    extent,
    motion_side_by_side,
    turn_summary,
    views_of,
)
from jerkplan.output.plots.motion_data import (
    inertia_box,
    missing_motion,
    motion_from_knots,
    motion_from_result,
)
from jerkplan.output.result_reader import read_result
from jerkplan.output.writer import WrittenResult, write_trajectory
from jerkplan.problem.knots_file import load_knots
from jerkplan.problem.loader import load_problem
from jerkplan.problem.overrides import parse_overrides
from jerkplan.trajectory.baseline import baseline_knots
from tests.support.plot_data import CONFIG, PAPER_KNOTS, ROOT, evaluated, planar_problem
from tests.support.robot_helpers import MASSES, mass_matrix

pytestmark = pytest.mark.slow  # draws motion figures and GIFs

UR5_CONFIG = ROOT / "configs" / "ur5-spacecraft.yaml"


@pytest.fixture(scope="module")
def planar_result(tmp_path_factory: pytest.TempPathFactory) -> WrittenResult:
    """The paper's knots on the planar robot, judged and written (CSV + JSON)."""
    return evaluated(tmp_path_factory.mktemp("planar"))


@pytest.fixture(scope="module")
def ur5_result(tmp_path_factory: pytest.TempPathFactory) -> WrittenResult:
    """The UR5 task's straight-line baseline knots, judged and written."""
    problem = load_problem(UR5_CONFIG)
    x = baseline_knots(problem.spline)
    folder = tmp_path_factory.mktemp("ur5")
    return write_trajectory(problem, x, folder / "result.csv", command="evaluate", started=0.0)


# ----------------------------------------------------------------- the planar robot by hand


def _rot(angle: np.ndarray) -> np.ndarray:
    """Planar rotations (..., 2, 2)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def _hand_frames(theta: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Base origin (0), joint 1, joint 2, end effector, relative to the base origin: (N, 4, 2).

    Base 1 m plate with its centroid at the origin, joint 1 at (0.5, 0) in base axes, links of
    1 m along their x axes (robots/planar2dof.urdf).
    """
    N = theta.shape[0]
    j1 = np.einsum("nij,j->ni", _rot(theta), [0.5, 0.0])
    u1 = np.stack([np.cos(theta + q[:, 0]), np.sin(theta + q[:, 0])], -1)
    u2 = np.stack([np.cos(theta + q[:, 0] + q[:, 1]), np.sin(theta + q[:, 0] + q[:, 1])], -1)
    return np.stack([np.zeros((N, 2)), j1, j1 + u1, j1 + u1 + u2], axis=1)


def _hand_com_offset(theta: np.ndarray, q: np.ndarray) -> np.ndarray:
    """System centre of mass minus the base origin, (N, 2): base com at the origin, link
    coms at the middle of each link."""
    f = _hand_frames(theta, q)
    m0, m1, m2 = MASSES
    c1, c2 = 0.5 * (f[:, 1] + f[:, 2]), 0.5 * (f[:, 2] + f[:, 3])
    return (m1 * c1 + m2 * c2) / (m0 + m1 + m2)


def _hand_base_rate(q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Zero-momentum base angular rate (N,) of the hand model (any base angle: see the
    guard in the test)."""
    out = np.empty(q.shape[0])
    for k in range(q.shape[0]):
        M = mass_matrix(np.array([0.0, 0.0, 0.0, q[k, 0], q[k, 1]]))
        out[k] = -np.linalg.solve(M[:3, :3], M[:3, 3:] @ qd[k])[2]
    return out


def _hand_base_angle(times: np.ndarray, x: np.ndarray, sub: int = 8) -> np.ndarray:
    """Base angle (N,) at ``times``: Simpson's rule on ``2 sub`` sub-intervals of each
    sampling interval, q and qd from the spline at the fine times."""
    spline = planar_problem().spline
    t0, t1 = times[:-1], times[1:]
    fine = t0[:, None] + (t1 - t0)[:, None] * np.linspace(0.0, 1.0, 2 * sub + 1)[None, :]
    # q and qd are continuous at the knots (the knots fix both), so either side will do
    flat = fine.ravel()
    rates = _hand_base_rate(spline.evaluate(x, flat, 0), spline.evaluate(x, flat, 1))
    rates = rates.reshape(fine.shape)
    h = (t1 - t0) / (2 * sub)
    weights = np.ones(2 * sub + 1)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    steps = h / 3.0 * (rates @ weights)
    return np.concatenate([[0.0], np.cumsum(steps)])


def test_hand_base_rate_does_not_depend_on_the_base_pose() -> None:
    # guard of the reference: rotating or moving the whole robot leaves its internal motion
    # alone, so the zero-momentum yaw rate computed at base pose 0 holds at any pose (1e-12:
    # rounding of a 5 x 5 solve).
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd = rng.uniform(-np.pi, np.pi, 2), rng.normal(size=2)
        pose = rng.normal(size=3)
        M = mass_matrix(np.concatenate([pose, q]))
        rate = -np.linalg.solve(M[:3, :3], M[:3, 3:] @ qd)[2]
        assert rate == pytest.approx(_hand_base_rate(q[None], qd[None])[0], abs=1e-12)


def test_planar_frames_are_the_hand_kinematics_at_the_momentum_conserving_base_pose(
    planar_result: WrittenResult,
) -> None:
    motion = motion_from_result(read_result(planar_result.csv_path))
    x = load_knots(PAPER_KNOTS, planar_problem())
    times = motion.times
    q = read_result(planar_result.csv_path).q

    theta = _hand_base_angle(times, x)
    # fixed system centre of mass, the base origin at 0 at the start
    com = _hand_com_offset(theta[:1], q[:1])[0]
    base = com - _hand_com_offset(theta, q)
    frames = base[:, None, :] + _hand_frames(theta, q)

    # Tolerance 1e-6 (rad, m): jerkplan integrates the base pose by a fourth-order
    # Hermite-Magnus step on the 50-per-segment grid (dt = 0.041 s); the reference (Simpson,
    # 16 sub-steps) is converged to 2e-11 rad (against 4 sub-steps: 5e-9). The observed
    # difference, jerkplan's own integration error, is 3.1e-7 rad and 4.0e-7 m on a 47 deg
    # turn (the centre of mass drifts by 3.5e-7 m); a pixel of the figure is ~3 mm.
    assert motion.planar and len(views_of(motion)) == 1
    assert float(np.max(np.abs(motion.base_turn() - theta))) < 1e-6
    np.testing.assert_allclose(motion.points[..., :2], frames, atol=1e-6)
    np.testing.assert_allclose(motion.points[..., 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(motion.com[:, :2], np.broadcast_to(com, (times.size, 2)), atol=1e-6)
    assert abs(float(theta[-1])) > 0.5  # the paper's knots turn the base by 47 deg: a real test


def test_fixed_base_frames_are_the_hand_kinematics_and_no_box(tmp_path: Path) -> None:
    problem = load_problem(CONFIG, parse_overrides(["robot.base=fixed"]))
    x = load_knots(PAPER_KNOTS, problem)
    written = write_trajectory(problem, x, tmp_path / "r.csv", command="evaluate", started=0.0)

    motion = motion_from_result(read_result(written.csv_path))

    q = read_result(written.csv_path).q
    frames = _hand_frames(np.zeros(q.shape[0]), q)
    np.testing.assert_allclose(motion.points[..., :2], frames, atol=1e-12)  # exact formulas
    assert motion.fixed_base and motion.box is None and motion.box_corners() is None
    np.testing.assert_allclose(motion.base_turn(), 0.0, atol=1e-12)
    assert turn_summary(motion) == "fixed base"


def test_3d_arm_links_stay_rigid_and_the_system_centre_of_mass_stays_put(
    ur5_result: WrittenResult,
) -> None:
    result = read_result(ur5_result.csv_path)
    motion = motion_from_result(result)

    assert not motion.planar and len(views_of(motion)) == 2
    assert result.ee_position is not None and result.base_attitude is not None
    # the drawn end effector is the CSV's (both Pinocchio frame placements, 1e-12 m)
    np.testing.assert_allclose(motion.end_effector, result.ee_position, atol=1e-12)
    # momentum conservation: the centre of mass does not move (integration error ~1e-10 m)
    np.testing.assert_allclose(motion.com, np.broadcast_to(motion.com[0], motion.com.shape),
                               atol=1e-6)  # fmt: skip
    # the base attitude drawn is the CSV's attitude column (its angle from the start)
    np.testing.assert_allclose(motion.base_turn(), result.base_attitude, atol=1e-9)
    assert float(result.base_attitude.max()) > 1e-3  # the base does turn
    # every drawn segment joins two frames fixed on one body or across a revolute joint
    # whose axis passes through both: the UR5's segments keep their lengths (1e-9 m)
    segments = [
        (a, b)
        for a, b in zip(motion.chain[:-1], motion.chain[1:], strict=True)
        if a >= 0 and b >= 0
    ]
    for a, b in segments:
        length = np.linalg.norm(motion.points[:, b] - motion.points[:, a], axis=1)
        np.testing.assert_allclose(length, length[0], atol=1e-9)


def test_motion_from_knots_is_the_motion_of_the_written_result(
    planar_result: WrittenResult,
) -> None:
    problem = planar_problem()
    from_knots = motion_from_knots(problem, load_knots(PAPER_KNOTS, problem))
    from_files = motion_from_result(read_result(planar_result.csv_path))

    # the same judged trajectory; the CSV keeps 15 significant digits
    np.testing.assert_allclose(from_knots.points, from_files.points, atol=1e-12)
    np.testing.assert_allclose(from_knots.base_rotation, from_files.base_rotation, atol=1e-12)
    np.testing.assert_array_equal(from_knots.knot_times, from_files.knot_times)


# --------------------------------------------------------------------------------- the box


def _grid_inertia(size: np.ndarray, axes: np.ndarray, mass: float, n: int = 40) -> np.ndarray:
    """Rotational inertia about the centre of a uniform box of edges ``size`` along ``axes``
    (columns), from n^3 equal point masses at the cell centres (a second method)."""
    u = (np.arange(n) + 0.5) / n - 0.5
    g = np.stack(np.meshgrid(u, u, u, indexing="ij"), -1).reshape(-1, 3) * size
    r = g @ axes.T
    w = mass / r.shape[0]
    return np.asarray(w * (np.sum(r * r) * np.eye(3) - r.T @ r))


def test_the_planar_base_is_its_one_metre_plate_and_the_ur5_spacecraft_a_cube() -> None:
    # robots/planar2dof.urdf: 40 kg, a 1 m square plate, izz 6.67 (= 40 / 6 to 3 digits)
    plate = inertia_box(40.0, np.diag([3.335, 3.335, 6.67]), np.zeros(3))
    assert plate is not None
    np.testing.assert_allclose(plate.size, [1.0, 1.0, 0.0], atol=1e-3)
    # configs/ur5-spacecraft.yaml: "a 1.5 m cube of 400 kg ... 150 kg m^2"
    cube = inertia_box(400.0, 150.0 * np.eye(3), np.array([0.0, 0.0, -0.8]))
    assert cube is not None
    np.testing.assert_allclose(cube.size, [1.5, 1.5, 1.5], rtol=1e-12)
    np.testing.assert_allclose(cube.axes, np.eye(3))
    assert inertia_box(0.0, np.zeros((3, 3)), np.zeros(3)) is None


def test_a_near_cube_is_drawn_along_the_body_axes() -> None:
    # 60 kg m^2 cube plus a small off-axis part: its principal axes are ill-conditioned (tilted
    # by degrees), the box is drawn along the body axes, the edge lengths stay the exact ones
    inertia = 60.0 * np.eye(3) + np.array([[0.3, 0.02, 0.1], [0.02, 0.0, 0.0], [0.1, 0.0, 0.2]])
    box = inertia_box(250.0, inertia, np.zeros(3))
    assert box is not None
    np.testing.assert_array_equal(box.axes, np.eye(3))
    moments = np.linalg.eigvalsh(inertia)
    squares = 6.0 * (moments.sum() - 2.0 * moments) / 250.0
    np.testing.assert_allclose(np.sort(box.size), np.sort(np.sqrt(squares)), rtol=1e-12)


def test_box_of_a_random_body_has_its_mass_and_principal_inertias() -> None:
    # 20 seeded boxes with distinct edges, random attitudes: inertia_box of their inertia
    # gives back a box whose point-grid inertia (second method) has the same principal
    # moments and axes. Tolerance 2e-3: the 40^3 grid's inertia is low by 1/n^2 = 6e-4.
    rng = np.random.default_rng(11)
    for _ in range(20):
        size = np.sort(rng.uniform(0.2, 2.0, 3)) * np.array([1.0, 1.3, 1.7])
        axes, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        mass = float(rng.uniform(1.0, 500.0))
        a, b, c = size
        inertia = axes @ np.diag(mass / 12 * np.array([b * b + c * c, a * a + c * c,
                                                        a * a + b * b])) @ axes.T  # fmt: skip
        box = inertia_box(mass, inertia, np.zeros(3))
        assert box is not None
        got = _grid_inertia(box.size, box.axes, mass)
        np.testing.assert_allclose(np.linalg.eigvalsh(got), np.linalg.eigvalsh(inertia),
                                   rtol=2e-3)  # fmt: skip
        np.testing.assert_allclose(got, inertia, atol=2e-3 * float(np.trace(inertia)))
        np.testing.assert_allclose(np.sort(box.size), np.sort(size), rtol=1e-9)


# ---------------------------------------------------------------------- figures and the GIF


def test_default_instants_are_start_knots_middles_and_end(planar_result: WrittenResult) -> None:
    motion = motion_from_result(read_result(planar_result.csv_path))
    np.testing.assert_allclose(default_instants(motion), [0, 1, 2, 3, 4, 5, 6])


def test_motion_png_from_memory_and_from_the_files_is_byte_identical(
    planar_result: WrittenResult, tmp_path: Path
) -> None:
    # solve --plots draws from the result in memory, jerkplan plot from the files
    memory = write_plots(planar_result.result, tmp_path / "memory", only={"motion"})
    files = write_plots(read_result(planar_result.csv_path), tmp_path / "files", only={"motion"})

    names = [f"{planar_result.csv_path.stem}-motion.png"]
    assert [p.name for p in memory.written] == [p.name for p in files.written] == names
    assert memory.written[0].read_bytes() == files.written[0].read_bytes()


def test_side_by_side_shares_the_scale_of_both_motions(planar_result: WrittenResult) -> None:
    problem = planar_problem()
    a = motion_from_result(read_result(planar_result.csv_path))
    b = motion_from_knots(problem, baseline_knots(problem.spline))

    fig = motion_side_by_side([a, b], ["paper knots", "baseline"])

    pictures = [ax for ax in fig.axes if ax.get_aspect() == 1.0]
    assert len(pictures) == 2
    assert pictures[0].get_xlim() == pictures[1].get_xlim()
    assert pictures[0].get_ylim() == pictures[1].get_ylim()
    assert "paper knots" in pictures[0].get_title() and "baseline" in pictures[1].get_title()


def test_the_window_holds_the_whole_arm_and_clips_only_a_big_spacecraft(
    planar_result: WrittenResult, ur5_result: WrittenResult
) -> None:
    for written, clipped in ((planar_result, False), (ur5_result, True)):
        motion = motion_from_result(read_result(written.csv_path))
        notes = []
        for view in views_of(motion):
            x0, x1, y0, y1 = extent([motion], view)
            xy = motion.points.reshape(-1, 3)[:, [view.i, view.j]]
            assert x0 < xy[:, 0].min() and xy[:, 0].max() < x1
            assert y0 < xy[:, 1].min() and xy[:, 1].max() < y1
            notes.append(clip_note(motion, (x0, x1, y0, y1), view))
        # the planar base (1 m) fits; the UR5's 1.5 m spacecraft under the arm is clipped
        assert any("clipped" in note for note in notes) == clipped, notes


def test_draw_motion_wants_one_axes_per_view(ur5_result: WrittenResult) -> None:
    motion = motion_from_result(read_result(ur5_result.csv_path))
    fig = Figure()
    with pytest.raises(ValueError, match="needs 2 axes"):
        draw_motion([fig.add_subplot()], motion)


def _gif_frames(data: bytes) -> tuple[int, tuple[int, int]]:
    """(frames, size) of a GIF, every frame decoded."""
    import io

    with Image.open(io.BytesIO(data)) as image:
        assert image.format == "GIF"
        count = 0
        for index in range(image.n_frames):
            image.seek(index)
            image.load()
            count += 1
        return count, image.size


def test_gif_has_the_requested_frames_and_decodes(
    planar_result: WrittenResult, tmp_path: Path
) -> None:
    motion = motion_from_result(read_result(planar_result.csv_path))

    path = write_motion_gif(motion, tmp_path / "motion.gif", frames=7)

    assert _gif_frames(path.read_bytes()) == (7, (640, 400))
    assert [p.name for p in tmp_path.iterdir()] == ["motion.gif"], "temporary file left"
    assert motion_gif_bytes(motion, frames=7) == path.read_bytes(), "not deterministic"


@pytest.mark.parametrize(("frames", "speed"), [(7, 1.0), (13, 1.0), (36, 2.0), (9, 0.5)])
def test_gif_plays_the_motion_in_its_own_time_divided_by_the_speed(
    planar_result: WrittenResult, frames: int, speed: float
) -> None:
    motion = motion_from_result(read_result(planar_result.csv_path))
    data = motion_gif_bytes(motion, frames=frames, speed=speed)
    import io

    with Image.open(io.BytesIO(data)) as image:
        delays = []
        for index in range(image.n_frames):
            image.seek(index)
            delays.append(image.info["duration"])  # ms
    # from the first frame to the last: the motion's duration / speed, each delay rounded to
    # GIF's 10 ms, so within half of that per interval
    duration = float(motion.times[-1] - motion.times[0])
    assert len(set(delays)) == 1
    assert abs(sum(delays[:-1]) / 1000 - duration / speed) <= 0.005 * (frames - 1)


# ----------------------------------------------------------------------- the command line


def _copy(result: WrittenResult, folder: Path) -> Path:
    folder.mkdir()
    csv_path = folder / "result.csv"
    csv_path.write_bytes(result.csv_path.read_bytes())
    (folder / "result.json").write_bytes(result.json_path.read_bytes())
    return csv_path


def test_plot_animate_writes_the_picture_and_the_gif(
    planar_result: WrittenResult, tmp_path: Path
) -> None:
    csv_path = _copy(planar_result, tmp_path / "in")
    out = tmp_path / "figures"

    run = CliRunner().invoke(app, ["plot", str(csv_path), "-o", str(out), "--animate",
                                   "--frames", "5"])  # fmt: skip

    assert run.exit_code == 0, run.output
    stem = csv_path.stem
    assert (out / f"{stem}-motion.png").stat().st_size > 20_000
    assert _gif_frames((out / f"{stem}-motion.gif").read_bytes())[0] == 5


def test_plot_animate_without_result_json_exits_2_and_writes_nothing(
    planar_result: WrittenResult, tmp_path: Path
) -> None:
    csv_path = _copy(planar_result, tmp_path / "in")
    csv_path.with_suffix(".json").unlink()
    out = tmp_path / "figures"

    run = CliRunner().invoke(app, ["plot", str(csv_path), "-o", str(out), "--animate"])

    assert run.exit_code == 2, run.output
    assert run.stderr.count("\n") == 1 and "Traceback" not in run.stderr
    assert run.stderr.startswith(f"error: {csv_path}: --animate") and "result.json" in run.stderr
    assert not out.exists()
    # without --animate the motion is one more figure the result cannot feed, with the reason
    report = write_plots(read_result(csv_path), out, only={"motion"})
    assert report.written == [] and "no result.json" in dict(report.skipped)["motion"]


def test_evaluate_animate_writes_the_gif_from_memory(tmp_path: Path) -> None:
    out = tmp_path / "run" / "result.csv"

    run = CliRunner().invoke(app, ["evaluate", str(CONFIG), "--knots", str(PAPER_KNOTS), "-o",
                                   str(out), "-q", "--animate", "--frames", "3"])  # fmt: skip

    assert run.exit_code == 3, run.output  # the paper's knots break a limit: still drawn
    assert _gif_frames((out.parent / "result-motion.gif").read_bytes())[0] == 3
    assert sorted(p.name for p in out.parent.iterdir()) == [
        "result-motion.gif",
        "result.csv",
        "result.json",
    ]


def test_a_robot_that_no_longer_loads_is_named_in_the_error(
    planar_result: WrittenResult, tmp_path: Path
) -> None:
    csv_path = _copy(planar_result, tmp_path / "in")
    json_path = csv_path.with_suffix(".json")
    doc = json.loads(json_path.read_text())
    doc["config"]["robot"]["urdf"] = str(tmp_path / "moved.urdf")
    json_path.write_text(json.dumps(doc))
    result = read_result(csv_path)

    reason = missing_motion(result)
    run = CliRunner().invoke(app, ["plot", str(csv_path), "-o", str(tmp_path / "f"),
                                   "--animate"])  # fmt: skip

    assert reason is not None and "config.robot.urdf" in reason and "moved.urdf" in reason
    assert run.exit_code == 2 and "config.robot.urdf" in run.stderr
    assert not (tmp_path / "f").exists()


def test_animate_on_a_sweeps_runs_csv_exits_2(tmp_path: Path) -> None:
    runs = tmp_path / "runs.csv"
    runs.write_text(",".join(HEAD_COLUMNS) + ",status\n")

    run = CliRunner().invoke(app, ["plot", str(runs), "--animate"])

    assert run.exit_code == 2 and "--animate" in run.stderr and "runs.csv" in run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["runs.csv"]


@pytest.mark.parametrize("frames", ["1", "401", "many"])
def test_bad_frame_counts_exit_2(planar_result: WrittenResult, frames: str) -> None:
    run = CliRunner().invoke(app, ["plot", str(planar_result.csv_path), "--animate",
                                   "--frames", frames])  # fmt: skip
    assert run.exit_code == 2 and "--frames" in run.stderr
