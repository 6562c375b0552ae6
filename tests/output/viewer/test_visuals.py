"""The arm's visual meshes: each URDF ``<visual>`` where the URDF puts it (primitives by hand,
the UR5's and Panda's meshes against Pinocchio's own geometry placements along a free-floating
motion), in its material's colour or grey, and reduced to the budget without moving."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import cKDTree

from jerkplan.output.plots.motion_data import robot_motion
from jerkplan.output.viewer.arm import frame_rotations
from jerkplan.output.viewer.visuals import (
    NEUTRAL_GREY,
    TRIANGLE_BUDGET,
    budgets,
    shape_mesh,
    visual_meshes,
    visual_model,
)
from jerkplan.robot.configuration import pin_configuration
from jerkplan.robot.examples import LOCKED
from jerkplan.robot.loading import load_robot
from jerkplan.robot.model import Robot
from jerkplan.robot.spec import BaseKind, RobotSpec

INERTIAL = (
    '<inertial><mass value="1"/>'
    '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
)
URDF = f"""<robot name="primitives">
  <material name="red"><color rgba="0.8 0.1 0.1 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.1"/><geometry><box size="0.2 0.1 0.05"/></geometry>
      <material name="red"/></visual>
  </link>
  <link name="l1">
    {INERTIAL}
    <visual><origin xyz="0 0 0.2" rpy="0.3 0 0"/>
      <geometry><cylinder radius="0.03" length="0.4"/></geometry>
      <material name="blue"><color rgba="0 0 1 1"/></material></visual>
    <visual><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <link name="l2">
    {INERTIAL}
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
</robot>
"""
TOL = 1e-9
"""m: placements composed in double precision on ~1 m robots (~1e-15 m), so 1e-9 m leaves
room for nothing but a wrong frame, placement or attitude."""
DIAGONAL = float(np.sqrt(3.0))


def _robot(urdf: Path | None, example: str | None, base: BaseKind = "fixed") -> Robot:
    spec = RobotSpec(urdf=urdf, example=example, base=base, end_effector=None, spacecraft=None)
    return load_robot(spec)


def test_primitives_sit_where_the_urdf_puts_them_in_its_colours(tmp_path: Path) -> None:
    path = tmp_path / "primitives.urdf"
    path.write_text(URDF)
    box, rod, ball = visual_meshes(_robot(path, None))
    # the box: on the base (frame 0), its corners +-(0.1, 0.05, 0.025) about z = 0.1
    assert (box.frame, box.color) == (0, pytest.approx((0.8, 0.1, 0.1, 1.0)))
    corners = {tuple(np.round(v, 12)) for v in box.mesh.vertices}
    want = {
        (sx * 0.1, sy * 0.05, 0.1 + sz * 0.025)
        for sx in (-1, 1)
        for sy in (-1, 1)
        for sz in (-1, 1)
    }
    assert corners == {tuple(np.round(w, 12)) for w in want}
    assert box.mesh.triangles.shape == (12, 3)
    # the cylinder: on joint 1's frame, its axis turned 0.3 rad about x, centre at z = 0.2
    assert (rod.frame, rod.color) == (1, (0.0, 0.0, 1.0, 1.0))
    c, s = np.cos(0.3), np.sin(0.3)
    local = (rod.mesh.vertices - [0.0, 0.0, 0.2]) @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    radius = np.hypot(local[:, 0], local[:, 1])
    assert np.all(np.isclose(radius, 0.03, atol=1e-12) | np.isclose(radius, 0.0, atol=1e-12))
    np.testing.assert_allclose(np.abs(local[:, 2]), 0.2, atol=1e-12)
    # the sphere: no material, so grey; every vertex 0.05 m from joint 1's origin
    assert (ball.frame, ball.color) == (1, NEUTRAL_GREY)
    np.testing.assert_allclose(np.linalg.norm(ball.mesh.vertices, axis=1), 0.05, atol=1e-12)


def test_a_missing_mesh_is_an_error_naming_it(tmp_path: Path) -> None:
    path = tmp_path / "missing.urdf"
    path.write_text(URDF.replace('<sphere radius="0.05"/>', '<mesh filename="nowhere.stl"/>'))
    with pytest.raises(ValueError, match=r"nowhere\.stl"):
        visual_meshes(_robot(path, None))


def test_budgets_share_the_total_in_proportion_and_never_add_triangles() -> None:
    assert budgets([1000, 3000], 2000) == [500, 1500]
    assert budgets([10, 3000], 100_000) == [10, 3000]
    assert budgets([1, 10_000_000], 1000) == [1, 999]
    assert sum(budgets([1932, 13488, 29428, 21022, 14072, 14072, 1658])) <= TRIANGLE_BUDGET


@pytest.mark.slow
@pytest.mark.parametrize("example", ["ur5", "panda_arm"])
def test_meshes_move_as_pinocchio_places_the_geometry(example: str) -> None:
    """Intact meshes (no budget) posed as the page poses them, its frame's origin plus its
    attitude, against ``pin.updateGeometryPlacements`` of the same visual model at seeded
    random joint positions and base poses."""
    robot = _robot(None, example, "free-flyer")
    meshes = visual_meshes(robot, example, total=10**9)
    geometry = visual_model(robot, LOCKED.get(example))
    assert [m.name for m in meshes] == [o.name for o in geometry.geometryObjects]
    rng = np.random.default_rng(11)
    N = 3
    q = rng.uniform(-2.0, 2.0, (N, robot.n_joints))
    quat = rng.normal(size=(N, 4))
    pose = np.concatenate(
        [rng.uniform(-1, 1, (N, 3)), quat / np.linalg.norm(quat, axis=1)[:, None]], 1
    )
    points = robot_motion(robot, np.arange(N, dtype=float), q, pose, np.zeros(0)).points
    rotations = frame_rotations(robot, q, pose)
    np.testing.assert_allclose(np.linalg.norm(rotations, axis=2), 1.0, atol=1e-12)
    data, gdata = robot.model.createData(), pin.GeometryData(geometry)
    for i in range(N):
        x = pin_configuration(robot, q[i], pin.XYZQUATToSE3(pose[i]))
        pin.updateGeometryPlacements(robot.model, data, geometry, gdata, x)
        for mesh, obj, placed in zip(meshes, geometry.geometryObjects, gdata.oMg, strict=True):
            original = shape_mesh(obj.geometry)
            assert original is not None
            want = original.vertices @ np.asarray(placed.rotation).T + np.asarray(
                placed.translation
            )
            R = pin.Quaternion(rotations[i, mesh.frame]).toRotationMatrix()
            got = points[i, mesh.frame] + mesh.mesh.vertices @ np.asarray(R).T
            np.testing.assert_allclose(got, want, rtol=0, atol=TOL, err_msg=mesh.name)


@pytest.mark.slow
@pytest.mark.parametrize("example", ["ur5", "panda_arm"])
def test_the_decimated_arm_keeps_to_its_budget_and_to_its_shape(example: str) -> None:
    """Every kept vertex within its grid cell's diagonal of an original vertex (the mean of a
    cell's vertices lies in the cell), every original vertex a triangle uses within two
    diagonals of a kept one (its cell's, or a neighbour's where its cell collapsed; about one
    on these meshes), and the cells a few millimetres: the arm's shape at that scale."""
    robot = _robot(None, example, "free-flyer")
    reduced = visual_meshes(robot, example)
    whole = visual_meshes(robot, example, total=10**9)
    assert sum(m.mesh.triangles.shape[0] for m in reduced) <= TRIANGLE_BUDGET
    assert sum(m.original_triangles for m in reduced) > TRIANGLE_BUDGET  # it had to reduce
    for small, full in zip(reduced, whole, strict=True):
        assert small.cell <= 0.006, (small.name, small.cell)  # m
        if small.cell == 0.0:
            np.testing.assert_array_equal(small.mesh.vertices, full.mesh.vertices)
            continue
        used = full.mesh.vertices[np.unique(full.mesh.triangles)]
        forward = cKDTree(full.mesh.vertices).query(small.mesh.vertices)[0]
        assert forward.max() <= DIAGONAL * small.cell + 1e-12, small.name
        backward = cKDTree(small.mesh.vertices).query(used)[0]
        assert backward.max() <= 2.0 * DIAGONAL * small.cell, small.name
