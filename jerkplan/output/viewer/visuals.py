"""The arm's URDF ``<visual>`` geometry as triangle meshes on its joint frames, for the viewer.

Pinocchio's VISUAL geometry model (coal: meshes already scaled by the URDF's ``scale``, and
boxes, cylinders, spheres and capsules) is built on the robot's model rebuilt from its URDF
with the same root joint and the same locked joints as `jerkplan.robot.loading` (as the
collision geometry is, `jerkplan.robot.geometry.collision_model`); example-robot-data's
``package://`` meshes resolve from its installed share folder. Each element becomes a
triangle mesh in the frame of the joint that carries it (its placement applied), reduced to
its share of `TRIANGLE_BUDGET` (`jerkplan.output.viewer.decimate`), with the URDF material's
colour or, where the URDF gives none, `NEUTRAL_GREY`. Geometry of another kind (a height
field, an octree) is left out.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.output.viewer.decimate import Mesh, decimate
from jerkplan.robot.chain import root_joint_id
from jerkplan.robot.examples import LOCKED, robots_folder
from jerkplan.robot.model import Robot

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

TRIANGLE_BUDGET = 60_000
"""Most triangles the arm's meshes keep in all: each element keeps its own count up to its
share of this, in proportion to its original count (so the arm keeps the relative detail its
modeller gave it). 60 000 triangles are about 1.5 MB of base64 in the page, the UR5 and
Panda clearly recognisable (their raw visuals have about 96 000 and 135 000)."""
NEUTRAL_GREY = (0.62, 0.62, 0.62, 1.0)
"""RGBA of an element whose URDF gives no material colour."""
SEGMENTS = 24
"""Sides of a tessellated cylinder, capsule or sphere (the sphere has half as many rings)."""


@dataclass(frozen=True)
class VisualMesh:
    """One ``<visual>`` element, as drawn.

    Attributes:
        name: Pinocchio's name of the element (``<link>_<k>``).
        frame: the frame that carries it: 0 the base frame (the root link's joint, the
            inertial frame for a fixed base), k >= 1 the k-th arm joint's frame (model order),
            as the scene's ``points``.
        mesh: vertices (V, 3) m in that frame, triangles (T, 3).
        color: RGBA, 0..1.
        original_triangles: the element's triangle count before decimation.
        cell: m, the decimation grid's cell edge (0: kept as it was).
    """

    name: str
    frame: int
    mesh: Mesh
    color: tuple[float, float, float, float]
    original_triangles: int
    cell: float


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Silence what the mesh loaders print on file descriptor 2."""
    saved = os.dup(2)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def visual_model(robot: Robot, locked: Mapping[str, float] | None = None) -> pin.GeometryModel:
    """The URDF's ``<visual>`` elements on the joints of a model built as ``robot.model``
    (same root joint; ``locked`` joints welded by ``pin.buildReducedModel``).

    Raises:
        ValueError, RuntimeError: a mesh that cannot be found or read.
    """
    folder = robots_folder()
    dirs = [] if folder is None else [str(folder.parent.parent), str(folder)]
    path = str(robot.urdf_path)
    root = {"free-flyer": pin.JointModelFreeFlyer(), "planar": pin.JointModelPlanar()}.get(
        robot.base
    )
    with _quiet():
        model = pin.buildModelFromUrdf(path) if root is None else pin.buildModelFromUrdf(path, root)
        geometry = pin.buildGeomFromUrdf(model, path, pin.GeometryType.VISUAL, package_dirs=dirs)
    if locked:
        q_ref = pin.neutral(model)
        ids = []
        for name, value in locked.items():
            j = int(model.getJointId(name))
            q_ref[model.joints[j].idx_q] = float(value)
            ids.append(j)
        model, geometry = pin.buildReducedModel(model, geometry, sorted(ids), q_ref)
    if list(model.names) != list(robot.model.names):
        raise ValueError("the visual geometry's joints are not the robot's")
    return geometry


def _lathe(profile: FloatArray, segments: int) -> Mesh:
    """The surface swept by ``profile`` (K, 2) [radius, z] m about the z axis."""
    phi = 2.0 * np.pi * np.arange(segments) / segments
    r, z = profile[:, 0, None], profile[:, 1, None]
    vertices = np.stack(
        [r * np.cos(phi), r * np.sin(phi), np.broadcast_to(z, r.shape[:1] + phi.shape)], axis=-1
    ).reshape(-1, 3)
    i = np.arange(profile.shape[0] - 1)[:, None] * segments
    j = np.arange(segments)[None, :]
    a, b = i + j, i + (j + 1) % segments
    c, d = a + segments, b + segments
    triangles = np.concatenate(
        [np.stack([a, c, b], -1).reshape(-1, 3), np.stack([b, c, d], -1).reshape(-1, 3)]
    )
    return Mesh(vertices, triangles.astype(np.int64))


def _round(radius: float, half: float, segments: int) -> Mesh:
    """A sphere (``half`` = 0) or a capsule of ``radius`` whose axis runs z = -half..half."""
    angle = np.linspace(0.0, np.pi, segments // 2 + 1)
    top, bottom = angle[angle <= np.pi / 2], angle[angle >= np.pi / 2]
    profile = np.concatenate(
        [
            np.stack([radius * np.sin(top), half + radius * np.cos(top)], -1),
            np.stack([radius * np.sin(bottom), -half + radius * np.cos(bottom)], -1),
        ]
    )
    return _lathe(profile, segments)


_BOX = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
_BOX_FACES = np.array(
    [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
     [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]],
    dtype=np.int64,
)  # fmt: skip


def shape_mesh(geometry: object, segments: int = SEGMENTS) -> Mesh | None:
    """A coal geometry as a triangle mesh in its own frame (None: a kind not drawn)."""
    import coal  # type: ignore[import-untyped]

    if isinstance(geometry, coal.BVHModelBase):
        get = geometry.tri_indices
        triangles = [(t[0], t[1], t[2]) for t in (get(i) for i in range(geometry.num_tris))]
        return Mesh(
            np.asarray(geometry.vertices(), dtype=np.float64).reshape(-1, 3),
            np.array(triangles, dtype=np.int64).reshape(-1, 3),
        )
    if isinstance(geometry, coal.Box):
        return Mesh(_BOX * np.asarray(geometry.halfSide, dtype=np.float64), _BOX_FACES.copy())
    if isinstance(geometry, coal.Sphere):
        return _round(float(geometry.radius), 0.0, segments)
    if isinstance(geometry, coal.Capsule):
        return _round(float(geometry.radius), float(geometry.halfLength), segments)
    if isinstance(geometry, coal.Cylinder):
        r, h = float(geometry.radius), float(geometry.halfLength)
        profile = np.array([[0.0, h], [r, h], [r, h], [r, -h], [r, -h], [0.0, -h]])
        return _lathe(profile, segments)  # the rim twice: the caps' edges stay sharp
    return None


def _placed(mesh: Mesh, placement: pin.SE3) -> Mesh:
    R, p = np.asarray(placement.rotation), np.asarray(placement.translation)
    return Mesh(mesh.vertices @ R.T + p, mesh.triangles)


def budgets(counts: list[int], total: int = TRIANGLE_BUDGET) -> list[int]:
    """Each element's triangle budget: its share of ``total`` in proportion to ``counts``
    (at least 1), or its own count where that is smaller."""
    whole = max(sum(counts), 1)
    return [min(c, max(1, total * c // whole)) for c in counts]


def visual_meshes(
    robot: Robot, example: str | None = None, total: int = TRIANGLE_BUDGET
) -> tuple[VisualMesh, ...]:
    """The drawn ``<visual>`` elements of ``robot`` (``example``: the example-robot-data
    name it was loaded as, for its locked joints), model order, reduced to ``total``
    triangles (`budgets`); empty without any.

    Raises:
        ValueError, RuntimeError: a mesh that cannot be found or read, a model whose joints
            differ from the robot's.
    """
    geometry = visual_model(robot, LOCKED.get(example or ""))
    root = root_joint_id(robot.base)
    found: list[tuple[str, int, Mesh, tuple[float, float, float, float]]] = []
    for obj in geometry.geometryObjects:
        mesh = shape_mesh(obj.geometry)
        if mesh is None or mesh.triangles.shape[0] == 0:
            continue
        colour = NEUTRAL_GREY
        if obj.overrideMaterial:  # the URDF gave a <material> colour
            r, g, b, a = (float(x) for x in np.clip(np.asarray(obj.meshColor), 0.0, 1.0))
            colour = (r, g, b, a)
        frame = max(int(obj.parentJoint) - root, 0)
        found.append((str(obj.name), frame, _placed(mesh, obj.placement), colour))
    allowed = budgets([m.triangles.shape[0] for _, _, m, _ in found], total)
    out = []
    for (name, frame, mesh, colour), budget in zip(found, allowed, strict=True):
        reduced = decimate(mesh, budget)
        out.append(
            VisualMesh(
                name=name,
                frame=frame,
                mesh=reduced.mesh,
                color=colour,
                original_triangles=int(mesh.triangles.shape[0]),
                cell=reduced.cell,
            )
        )
    return tuple(out)
