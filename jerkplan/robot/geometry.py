"""The arm's collision geometry and the capsules that stand in for it.

Each ``<collision>`` element of the URDF (a mesh, box, cylinder, sphere or capsule, loaded by
Pinocchio's geometry model through coal; example-robot-data's ``package://`` meshes resolve
from its installed share folder) gets one capsule that contains it (`fit_capsule`): never
smaller than the geometry, so a clearance met by the capsules is met by the robot. A robot
without any ``<collision>`` gets capsules along its links, from each joint frame to its
children's (and to the end-effector frame), of a radius the problem file gives.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.robot.chain import root_joint_id
from jerkplan.robot.distance import segment_distance
from jerkplan.robot.model import Robot

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class StandIns:
    """Capsules standing in for the robot's collision geometry (G of them).

    Attributes:
        names: each one's name (the URDF link's, ``link_0`` for its first element, ...).
        links: the URDF link each belongs to (SRDF pairs name links).
        joint: (G,), the arm joint (0..n-1) whose frame carries it, -1 for the base.
        start, end: (G, 3), m, the segment's ends in that joint's frame (the base frame).
        radius: (G,), m.
        source: per stand-in, the coal geometry and its placement in the joint frame it
            stands in for (for checks against coal), or None for a link capsule.
    """

    names: tuple[str, ...]
    links: tuple[str, ...]
    joint: IntArray
    start: FloatArray
    end: FloatArray
    radius: FloatArray
    source: tuple[tuple[object, pin.SE3] | None, ...]

    @property
    def count(self) -> int:
        return len(self.names)


def fit_capsule(points: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """A capsule containing every point of ``points`` (N, 3): its segment's ends and radius.

    The segment lies on the points' principal axis; its ends are pulled in as far as the end
    caps of the radius that the farthest point from the axis needs still cover every point,
    and the radius is then the largest distance of a point from that segment (so every point,
    and their convex hull, is inside).
    """
    centre = points.mean(axis=0)
    centred = points - centre
    if points.shape[0] < 2 or float(np.abs(centred).max()) == 0.0:
        return centre.copy(), centre.copy(), 0.0
    _, vectors = np.linalg.eigh(centred.T @ centred)
    axis = vectors[:, -1]
    s = centred @ axis
    perp = np.linalg.norm(centred - s[:, None] * axis[None, :], axis=1)
    r0 = float(perp.max())
    reach = np.sqrt(np.maximum(r0 * r0 - perp * perp, 0.0))
    lo, hi = float((s + reach).min()), float((s - reach).max())
    if lo > hi:
        lo = hi = 0.5 * (lo + hi)
    a, b = centre + lo * axis, centre + hi * axis
    n = points.shape[0]
    d, _, _ = segment_distance(
        points, points, np.broadcast_to(a, (n, 3)), np.broadcast_to(b, (n, 3))
    )
    return a, b, float(d.max())


_BOX_CORNERS = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)


def _shape_capsule(
    geometry: object, placement: pin.SE3
) -> tuple[FloatArray, FloatArray, float] | None:
    """The capsule containing a coal shape placed at ``placement`` in its joint frame."""
    import coal  # type: ignore[import-untyped]

    R, p = np.asarray(placement.rotation), np.asarray(placement.translation)
    if isinstance(geometry, coal.Sphere):
        return p.copy(), p.copy(), float(geometry.radius)
    if isinstance(geometry, coal.Capsule | coal.Cylinder):
        half = float(geometry.halfLength)
        axis = R[:, 2] * half
        return p - axis, p + axis, float(geometry.radius)
    if isinstance(geometry, coal.Box):
        points = (_BOX_CORNERS * np.asarray(geometry.halfSide)) @ R.T + p
        return fit_capsule(points)
    if isinstance(geometry, coal.BVHModelBase):
        points = np.asarray(geometry.vertices()) @ R.T + p
        return fit_capsule(points)
    if isinstance(geometry, coal.ConvexBase):
        points = np.asarray(geometry.points()) @ R.T + p
        return fit_capsule(points)
    return None


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Silence what the mesh loaders print on file descriptor 2."""
    import os

    saved = os.dup(2)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def collision_model(
    robot: Robot, package_dirs: list[Path], locked: Mapping[str, float] | None = None
) -> pin.GeometryModel:
    """The URDF's ``<collision>`` elements on ``robot.model``'s joints.

    The model is rebuilt from the URDF with the same root joint (and the same locked joints,
    welded by ``pin.buildReducedModel``) so that the geometry's parent joints are the robot's.

    Raises:
        ValueError, RuntimeError: a mesh that cannot be found or read (the caller names it).
    """
    path = str(robot.urdf_path)
    root = {"free-flyer": pin.JointModelFreeFlyer(), "planar": pin.JointModelPlanar()}.get(
        robot.base
    )
    with _quiet():
        model = pin.buildModelFromUrdf(path) if root is None else pin.buildModelFromUrdf(path, root)
        dirs = [str(d) for d in package_dirs]
        geometry = pin.buildGeomFromUrdf(model, path, pin.GeometryType.COLLISION, package_dirs=dirs)
    if locked:
        q_ref = pin.neutral(model)
        ids = []
        for name, value in locked.items():
            j = int(model.getJointId(name))
            q_ref[model.joints[j].idx_q] = float(value)
            ids.append(j)
        model, geometry = pin.buildReducedModel(model, geometry, sorted(ids), q_ref)
    return geometry


def mesh_stand_ins(robot: Robot, geometry: pin.GeometryModel) -> StandIns:
    """One capsule per collision element of ``geometry`` (`collision_model`).

    Raises:
        ValueError: an element of a kind no capsule is fitted to (named).
    """
    root = root_joint_id(robot.base)
    model = robot.model
    names, links, joints, starts, ends, radii, sources = [], [], [], [], [], [], []
    for obj in geometry.geometryObjects:
        fitted = _shape_capsule(obj.geometry, obj.placement)
        if fitted is None:
            kind = type(obj.geometry).__name__
            raise ValueError(
                f"collision element {obj.name!r} is a {kind}, which jerkplan cannot bound"
            )
        a, b, r = fitted
        joint = int(obj.parentJoint)
        names.append(str(obj.name))
        links.append(str(model.frames[int(obj.parentFrame)].name))
        joints.append(joint - root - 1 if joint > root else -1)
        starts.append(a)
        ends.append(b)
        radii.append(r)
        sources.append((obj.geometry, pin.SE3(obj.placement)))
    return StandIns(
        names=tuple(names),
        links=tuple(links),
        joint=np.array(joints, dtype=np.int64),
        start=np.array(starts, dtype=np.float64).reshape(-1, 3),
        end=np.array(ends, dtype=np.float64).reshape(-1, 3),
        radius=np.array(radii, dtype=np.float64),
        source=tuple(sources),
    )


def link_stand_ins(robot: Robot, radius: float) -> StandIns:
    """Capsules of ``radius`` (m) along the links: from each arm joint's frame to each child
    joint's frame, and from the end effector's joint to the end-effector frame; a joint with
    neither gets a sphere at its origin."""
    chain, model = robot.chain, robot.model
    root = root_joint_id(robot.base)
    ee = model.frames[robot.ee_frame_id]
    ee_joint = int(ee.parentJoint) - root - 1
    names, links, joints, starts, ends = [], [], [], [], []
    for k in range(chain.n):
        targets = [chain.place_pos[c] for c in range(chain.n) if chain.parent[c] == k]
        if k == ee_joint:
            targets.append(np.asarray(ee.placement.translation))
        targets = [t for t in targets if float(np.linalg.norm(t)) > 0.0] or [np.zeros(3)]
        link = str(model.frames[model.getFrameId(str(model.names[k + root + 1]))].name)
        for index, target in enumerate(targets):
            names.append(f"{robot.joint_names[k]}_link{'' if index == 0 else f'_{index}'}")
            links.append(link)
            joints.append(k)
            starts.append(np.zeros(3))
            ends.append(np.asarray(target, dtype=np.float64))
    G = len(names)
    return StandIns(
        names=tuple(names),
        links=tuple(links),
        joint=np.array(joints, dtype=np.int64),
        start=np.array(starts).reshape(G, 3),
        end=np.array(ends).reshape(G, 3),
        radius=np.full(G, float(radius)),
        source=(None,) * G,
    )
