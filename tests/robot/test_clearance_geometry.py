"""The clearance stand-ins and their closed-form distances, against coal.

- capsule-capsule and capsule-box distances against coal on the same primitive shapes at
  seeded random placements (1e-9 m: both are exact up to rounding on metre-sized shapes);
- penetrating capsule-box pairs against a dense scan of the box's signed distance along the
  segment (the closed form is the minimum: never above the scan, and within its resolution);
- the UR5's stand-ins never report more clearance than coal on its meshes (and the box);
- the pairs: the SRDF's disabled ones absent, constant and always-touching ones excluded.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from jerkplan.robot.clearance_setup import clearance_geometry
from jerkplan.robot.configuration import pin_configuration
from jerkplan.robot.distance import (
    point_box_signed_distance,
    segment_box_signed_distance,
    segment_distance,
)
from jerkplan.robot.examples import robots_folder
from jerkplan.robot.geometry import collision_model, fit_capsule
from tests.support.robot_helpers import robot

TOLERANCE = 1e-9
"""m: two exact computations of a distance of order 1 m agree to rounding (GJK on
primitives converges to ~1e-12 here)."""


def _frame(a: np.ndarray, b: np.ndarray) -> pin.SE3:
    """A placement whose z axis runs from ``a`` to ``b``, centred between them."""
    axis = (b - a) / np.linalg.norm(b - a)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, axis)
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(axis, x), axis])
    return pin.SE3(R, 0.5 * (a + b))


def _coal_distance(s1: object, m1: pin.SE3, s2: object, m2: pin.SE3) -> float:
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    coal.distance(s1, coal.Transform3s(m1), s2, coal.Transform3s(m2), request, result)
    return float(result.min_distance)


def test_capsule_pairs_match_coal() -> None:
    rng = np.random.default_rng(3)
    count = 300
    p0, p1, q0, q1 = (rng.normal(size=(count, 3)) for _ in range(4))
    r1, r2 = rng.uniform(0.01, 0.2, count), rng.uniform(0.01, 0.2, count)
    d, _, _ = segment_distance(p0, p1, q0, q1)
    ours = d - r1 - r2
    theirs = np.array(
        [
            _coal_distance(
                coal.Capsule(r1[k], float(np.linalg.norm(p1[k] - p0[k]))),
                _frame(p0[k], p1[k]),
                coal.Capsule(r2[k], float(np.linalg.norm(q1[k] - q0[k]))),
                _frame(q0[k], q1[k]),
            )
            for k in range(count)
        ]
    )
    apart = ours > 1e-3
    assert apart.sum() > 200
    np.testing.assert_allclose(ours[apart], theirs[apart], rtol=0.0, atol=TOLERANCE)


def test_capsule_box_pairs_match_coal() -> None:
    rng = np.random.default_rng(4)
    count = 300
    p0, p1 = rng.normal(size=(count, 3)), rng.normal(size=(count, 3))
    half = rng.uniform(0.05, 0.6, (count, 3))
    radius = rng.uniform(0.01, 0.1, count)
    d, _ = segment_box_signed_distance(p0, p1, half)
    ours = d - radius
    theirs = np.array(
        [
            _coal_distance(
                coal.Capsule(radius[k], float(np.linalg.norm(p1[k] - p0[k]))),
                _frame(p0[k], p1[k]),
                coal.Box(*(2.0 * half[k])),
                pin.SE3.Identity(),
            )
            for k in range(count)
        ]
    )
    apart = ours > 1e-3
    assert apart.sum() > 100
    np.testing.assert_allclose(ours[apart], theirs[apart], rtol=0.0, atol=TOLERANCE)


def test_penetrating_segment_box_is_the_scanned_minimum() -> None:
    rng = np.random.default_rng(5)
    count = 2000
    p0, p1 = 0.4 * rng.normal(size=(count, 3)), 0.4 * rng.normal(size=(count, 3))
    half = rng.uniform(0.05, 0.4, (count, 3))
    d, s = segment_box_signed_distance(p0, p1, half)
    grid = np.linspace(0.0, 1.0, 2001)
    points = p0[:, None] + grid[None, :, None] * (p1 - p0)[:, None]
    scan = point_box_signed_distance(points, half[:, None]).min(axis=1)
    assert (d < 0).mean() > 0.3
    # the closed form is a minimum: never above the scan; the scan misses it by at most
    # the 1-Lipschitz function's change over half a grid step
    step = np.linalg.norm(p1 - p0, axis=1) / 2000
    assert np.all(d <= scan + 1e-12)
    assert np.all(scan - d <= 0.5 * step + 1e-12)
    witness = point_box_signed_distance(p0 + s[:, None] * (p1 - p0), half)
    np.testing.assert_allclose(witness, d, rtol=0.0, atol=1e-12)


def test_fitted_capsule_contains_the_points() -> None:
    rng = np.random.default_rng(6)
    points = rng.normal(size=(500, 3)) * np.array([0.3, 0.05, 0.08])
    a, b, r = fit_capsule(points)
    d, _, _ = segment_distance(
        points, points, np.broadcast_to(a, points.shape), np.broadcast_to(b, points.shape)
    )
    assert d.max() <= r + 1e-12


@pytest.fixture(scope="module")
def ur5():  # type: ignore[no-untyped-def]
    ur5 = robot("ur5")
    return ur5, clearance_geometry(ur5, None)


def test_ur5_pairs_follow_the_srdf_and_exclusions(ur5) -> None:  # type: ignore[no-untyped-def]
    _, geometry = ur5
    pairs = {frozenset(n) for n in geometry.names}
    # disabled by ur5.srdf: adjacent links
    assert frozenset(("shoulder_link_0", "upper_arm_link_0")) not in pairs
    assert frozenset(("forearm_link_0", "wrist_1_link_0")) not in pairs
    # kept: links that can meet
    assert frozenset(("shoulder_link_0", "forearm_link_0")) in pairs
    assert frozenset(("ee_link_0", "spacecraft")) in pairs
    excluded = {(e.first, e.second): e.reason for e in geometry.excluded}
    # wrist_3_link and ee_link ride on one joint: their distance never changes
    assert excluded[("wrist_3_link_0", "ee_link_0")] == "constant"
    for e in geometry.excluded:
        assert frozenset((e.first, e.second)) not in pairs


def test_ur5_stand_ins_never_report_more_clearance_than_the_meshes(ur5) -> None:  # type: ignore[no-untyped-def]
    model_robot, geometry = ur5
    folder = robots_folder()
    assert folder is not None
    meshes = collision_model(model_robot, [folder.parent.parent, folder])
    names = [obj.name for obj in meshes.geometryObjects]
    data = model_robot.model.createData()
    geometry_data = pin.GeometryData(meshes)
    box = geometry.boxes[0]
    box_shape = coal.Box(*(2.0 * box.half))
    box_pose = pin.SE3(box.axes, box.centre)
    rng = np.random.default_rng(7)
    lower = np.where(np.isfinite(model_robot.q_lower), model_robot.q_lower, -np.pi)
    upper = np.where(np.isfinite(model_robot.q_upper), model_robot.q_upper, np.pi)
    checked = 0
    for _ in range(25):
        q = lower + (upper - lower) * rng.random(model_robot.n_joints)
        ours, _, _ = geometry.distances(q[None, :])
        pin.updateGeometryPlacements(
            model_robot.model, data, meshes, geometry_data, pin_configuration(model_robot, q)
        )
        for c, (first, second) in enumerate(geometry.names):
            i = names.index(first)
            shape_i, pose_i = meshes.geometryObjects[i].geometry, geometry_data.oMg[i]
            if second == "spacecraft":
                shape_j, pose_j = box_shape, box_pose
            else:
                j = names.index(second)
                shape_j, pose_j = meshes.geometryObjects[j].geometry, geometry_data.oMg[j]
            theirs = _coal_distance(shape_i, pose_i, shape_j, pose_j)
            if theirs > 0.0:  # coal's distance between meshes is exact when they are apart
                assert ours[0, c] <= theirs + 1e-9, (first, second)
                checked += 1
    assert checked > 300
