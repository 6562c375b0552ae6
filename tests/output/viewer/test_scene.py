"""The motion a viewer page holds is the robot's: Pinocchio's frame placements at the CSV's
instants, composed with the base pose the CSV records (and the CSV's own end-effector and base
columns agree)."""

from __future__ import annotations

import base64
import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from typer.testing import CliRunner

from jerkplan.cli.app import app
from jerkplan.output.plots.motion_data import result_robot
from jerkplan.output.result_reader import read_result
from jerkplan.output.viewer import arm as arm_module
from jerkplan.output.viewer import scene as scene_module
from jerkplan.output.viewer.scene import kept_samples
from jerkplan.output.viewer.visuals import TRIANGLE_BUDGET, visual_meshes
from jerkplan.robot.chain import root_joint_id
from jerkplan.robot.configuration import pin_configuration
from tests.output.viewer.reading import scene_in

TOL = 1e-9
"""m (and rotation entries): the page keeps 12 decimals, the CSV 15 significant digits and
Pinocchio's kinematics is exact to ~1e-15 m on these 1-m robots, so 1e-9 leaves room for
nothing but a wrong frame, joint or instant."""
ROTATION_TOL = 1e-8
"""The frame attitudes keep 9 decimals of each quaternion entry: a rotation entry is then off
by at most ~4 x 5e-10."""


def _view(csv: Path, out: Path) -> dict[str, object]:
    run = CliRunner().invoke(app, ["view", str(csv), "-o", str(out)])
    assert run.exit_code == 0, run.output
    return scene_in(out)


def _check_against_pinocchio(csv: Path, scene: dict[str, object]) -> None:
    """Every embedded sample against an independent forward kinematics: the arm's frames in
    its base frame (base at the identity), moved by the CSV's base pose at the same instant."""
    data = read_result(csv)
    robot = result_robot(data)
    model, work = robot.model, robot.model.createData()
    root = root_joint_id(robot.base)
    times = np.asarray(scene["times"])
    points = np.asarray(scene["points"])
    rotations = np.asarray(scene["base_rotation"]).reshape(-1, 3, 3)
    rows = np.searchsorted(data.time, times)  # the CSV rows of the kept instants
    np.testing.assert_array_equal(data.time[rows], times)
    joints = list(range(root + 1, model.njoints))
    assert scene["labels"] == ["base", *(model.names[j] for j in joints), "end effector"]
    assert points.shape == (times.size, len(joints) + 2, 3)
    fixed = robot.base == "fixed"
    for k, row in enumerate(rows):
        x = pin_configuration(robot, data.q[row], None if fixed else pin.SE3.Identity())
        pin.framesForwardKinematics(model, work, x)
        if fixed:
            base = pin.SE3.Identity()
        else:
            assert data.base_position is not None and data.base_quaternion is not None
            pose = np.concatenate([data.base_position[row], data.base_quaternion[row]])
            base = pin.XYZQUATToSE3(pose)
        local = [work.oMi[root], *(work.oMi[j] for j in joints), work.oMf[robot.ee_frame_id]]
        expected = np.array([(base * placement).translation for placement in local])
        np.testing.assert_allclose(points[k], expected, rtol=0, atol=TOL)
        np.testing.assert_allclose(rotations[k], base.rotation, rtol=0, atol=TOL)
        if "frame_rotations" in scene:  # the frames that carry the meshes: base and joints
            quaternions = np.asarray(scene["frame_rotations"])[k]
            assert quaternions.shape == (len(joints) + 1, 4)
            for quaternion, placement in zip(quaternions, local[:-1], strict=True):
                attitude = pin.Quaternion(quaternion).toRotationMatrix()
                want = (base * placement).rotation
                np.testing.assert_allclose(attitude, want, rtol=0, atol=ROTATION_TOL)
    assert data.ee_position is not None
    np.testing.assert_allclose(points[:, -1], data.ee_position[rows], rtol=0, atol=TOL)
    if not fixed:
        assert data.base_position is not None
        np.testing.assert_allclose(points[:, 0], data.base_position[rows], rtol=0, atol=TOL)
        turn = np.abs(rotations - rotations[0]).max()
        assert max(np.ptp(points[:, 0], axis=0).max(), turn) > 1e-4  # the base pose matters


def test_the_page_holds_the_frame_placements_at_every_sample(
    view_result: Path, tmp_path: Path
) -> None:
    scene = _view(view_result, tmp_path / "page.html")
    assert len(scene["times"]) == read_result(view_result).time.size  # type: ignore[arg-type]
    _check_against_pinocchio(view_result, scene)
    assert (scene["box"] is None) == (scene["fixed_base"] is True)
    assert scene["planar"] == view_result.stem.startswith("planar")
    # the planar robot's URDF has no <visual>: cylinders; the example robots' meshes
    meshed = not view_result.stem.startswith("planar")
    assert ("meshes" in scene, "frame_rotations" in scene) == (meshed, meshed)
    assert "arm_note" not in scene


def test_the_page_holds_the_decimated_meshes_as_float32_and_uint32(
    mesh_result: Path, tmp_path: Path
) -> None:
    scene = _view(mesh_result, tmp_path / "page.html")
    data = read_result(mesh_result)
    assert data.document is not None
    example = data.document.config.robot.example
    meshes = visual_meshes(result_robot(data), example)
    entries = scene["meshes"]
    assert isinstance(entries, list) and len(entries) == len(meshes) > 0
    for entry, mesh in zip(entries, meshes, strict=True):
        vertices = np.frombuffer(base64.b64decode(entry["vertices"]), "<f4").reshape(-1, 3)
        triangles = np.frombuffer(base64.b64decode(entry["triangles"]), "<u4").reshape(-1, 3)
        assert (entry["vertex_count"], entry["triangle_count"]) == (
            vertices.shape[0],
            triangles.shape[0],
        )
        np.testing.assert_array_equal(vertices, mesh.mesh.vertices.astype(np.float32))
        np.testing.assert_array_equal(triangles, mesh.mesh.triangles)
        assert entry["frame"] == mesh.frame and entry["name"] == mesh.name
        # the element's colour as loaded: grey where Pinocchio reports no URDF material (the
        # newest versions for these URDFs; older ones pass their <material> colour through)
        assert entry["color"] == pytest.approx(list(mesh.color), abs=1e-6)  # float32 in pin
    assert sum(int(e["triangle_count"]) for e in entries) <= TRIANGLE_BUDGET


def test_visuals_that_cannot_be_read_leave_the_cylinders_and_say_why(
    ur5_result: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def unreadable(*args: object, **kwargs: object) -> None:
        raise ValueError("Mesh base.dae could not be found.")

    monkeypatch.setattr(arm_module, "visual_meshes", unreadable)
    scene = _view(ur5_result, tmp_path / "page.html")
    assert "meshes" not in scene and "frame_rotations" not in scene
    note = scene["arm_note"]
    assert isinstance(note, str) and "base.dae could not be found" in note


def test_a_long_motion_keeps_evenly_spread_samples_that_are_still_exact(
    ur5_result: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(scene_module, "MAX_SAMPLES", 37)
    scene = _view(ur5_result, tmp_path / "page.html")
    times = np.asarray(scene["times"])
    data = read_result(ur5_result)
    assert times.size == 37 and times[0] == data.time[0] and times[-1] == data.time[-1]
    _check_against_pinocchio(ur5_result, scene)


def test_the_worst_instants_are_result_json_s_peaks(view_result: Path, tmp_path: Path) -> None:
    scene = _view(view_result, tmp_path / "page.html")
    limits = json.loads(view_result.with_suffix(".json").read_text())["limits"]
    expected = sorted(
        (kind, entry["peak"]["time"], entry["peak"]["channel"])
        for kind, entry in limits.items()
        if entry.get("peak") is not None
    )
    marks = scene["worst"]
    assert isinstance(marks, list) and marks
    assert sorted((m["kind"], m["time"], m["channel"]) for m in marks) == expected
    assert [m["time"] for m in marks] == sorted(m["time"] for m in marks)


@pytest.mark.parametrize("seed", range(20))
def test_kept_samples_are_increasing_include_both_ends_and_number_at_most_the_cap(
    seed: int,
) -> None:
    rng = np.random.default_rng(seed)
    count, most = int(rng.integers(2, 5000)), int(rng.integers(2, 600))
    kept = kept_samples(count, most)
    assert kept.size == min(count, most)
    assert kept[0] == 0 and kept[-1] == count - 1 and np.all(np.diff(kept) > 0)
    if count > most:  # evenly spread: gaps differ by at most one sample
        assert np.ptp(np.diff(kept)) <= 1
