"""A robot's clearance geometry from its URDF, its SRDF and the problem's spacecraft and zones.

The arm's stand-ins are capsules fitted to the URDF's ``<collision>`` elements
(`jerkplan.robot.geometry.mesh_stand_ins`) or, for a robot with none, capsules of a given
radius along its links (`link_stand_ins`). The SRDF is example-robot-data's, where it ships
one for the example (`SRDF_FILES`); the spacecraft is the base body's uniform box
(`jerkplan.robot.clearance.spacecraft_box`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from jerkplan.errors import InputError
from jerkplan.robot.clearance import (
    Box,
    Capsule,
    ClearanceGeometry,
    build_geometry,
    spacecraft_box,
    srdf_disabled,
)
from jerkplan.robot.examples import EXAMPLES, LOCKED, robots_folder
from jerkplan.robot.geometry import collision_model, link_stand_ins, mesh_stand_ins
from jerkplan.robot.model import Robot

FloatArray = NDArray[np.float64]

SRDF_FILES: dict[str, str] = {
    "ur5": "ur_description/srdf/ur5.srdf",
    "panda_arm": "panda_description/srdf/panda.srdf",
}
"""The SRDF example-robot-data ships for an example robot (its disabled pairs are respected)."""


@dataclass(frozen=True)
class Zone:
    """A keep-out zone as the problem file gives it, m, in ``frame``: ``spacecraft`` (the
    base frame) or ``inertial`` (the base frame at t = 0).

    ``kind`` is ``sphere`` (``centre``, ``radius``), ``capsule`` (``start``, ``end``,
    ``radius``) or ``box`` (``centre``, ``size``: full edge lengths along the base axes).
    """

    name: str
    kind: str
    frame: str = "spacecraft"
    centre: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    end: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)


def _example_of(robot: Robot) -> str | None:
    folder = robots_folder()
    if folder is None:
        return None
    for name, rel in EXAMPLES.items():
        if (folder / rel).resolve() == Path(robot.urdf_path).resolve():
            return "panda_arm" if name == "panda" else name
    return None


def clearance_geometry(
    robot: Robot,
    link_radius: float | None,
    zones: Sequence[Zone] = (),
    *,
    file: Path | None = None,
) -> ClearanceGeometry:
    """The clearance geometry of ``robot`` (module docstring).

    Raises:
        InputError: a robot without ``<collision>`` geometry and no ``robot.link_radius``,
            or a collision mesh that cannot be read.
    """
    folder = robots_folder()
    dirs = [] if folder is None else [folder.parent.parent, folder]
    example = _example_of(robot)
    locked = LOCKED.get(example or "")
    try:
        geometry = collision_model(robot, dirs, locked)
    except (ValueError, RuntimeError) as exc:
        raise InputError(
            f"cannot read the collision geometry of {Path(robot.urdf_path).name}: {exc}",
            file=file,
            field="limits.clearance",
        ) from None
    if len(geometry.geometryObjects) > 0:
        try:
            arm = mesh_stand_ins(robot, geometry)
        except ValueError as exc:
            raise InputError(str(exc), file=file, field="limits.clearance") from None
    elif link_radius is not None:
        arm = link_stand_ins(robot, link_radius)
    else:
        raise InputError(
            f"{Path(robot.urdf_path).name} has no <collision> geometry for the clearance "
            "limit; give robot.link_radius (m) for capsules along its links",
            file=file,
            field="limits.clearance",
        )
    boxes: list[Box] = []
    if robot.base != "fixed":
        box = spacecraft_box(robot.chain.base_mass, robot.chain.base_inertia, robot.chain.base_com)
        if box is not None:
            boxes.append(box)
    capsules: list[Capsule] = []
    for zone in zones:
        if zone.kind == "box":
            boxes.append(
                Box(
                    zone.name,
                    np.array(zone.centre),
                    np.eye(3),
                    0.5 * np.array(zone.size),
                    zone.frame,
                )
            )
        elif zone.kind == "sphere":
            centre = np.array(zone.centre, dtype=np.float64)
            capsules.append(Capsule(zone.name, centre, centre.copy(), zone.radius, zone.frame))
        else:
            capsules.append(
                Capsule(
                    zone.name, np.array(zone.start), np.array(zone.end), zone.radius, zone.frame
                )
            )
    srdf = SRDF_FILES.get(example or "")
    disabled = srdf_disabled(folder / srdf) if srdf is not None and folder is not None else None
    return build_geometry(
        robot,
        arm,
        tuple(boxes),
        tuple(capsules),
        frozenset(zone.name for zone in zones),
        disabled,
    )


def mesh_distances(
    robot: Robot, pairs: Sequence[tuple[str, str]], q: FloatArray
) -> list[float | None]:
    """coal's distance (m) between the collision geometry of each pair of stand-in names at
    configuration ``q`` (n,), base frame; the spacecraft is its box, a zone its own shape;
    None for a pair coal reports in contact (its depth is not a clearance)."""
    import coal  # type: ignore[import-untyped]
    import pinocchio as pin

    from jerkplan.robot.configuration import pin_configuration

    folder = robots_folder()
    dirs = [] if folder is None else [folder.parent.parent, folder]
    example = _example_of(robot)
    meshes = collision_model(robot, dirs, LOCKED.get(example or ""))
    names = [obj.name for obj in meshes.geometryObjects]
    data = robot.model.createData()
    geometry_data = pin.GeometryData(meshes)
    pin.updateGeometryPlacements(
        robot.model, data, meshes, geometry_data, pin_configuration(robot, q)
    )
    box = spacecraft_box(robot.chain.base_mass, robot.chain.base_inertia, robot.chain.base_com)
    out: list[float | None] = []
    for first, second in pairs:
        shapes = []
        for name in (first, second):
            if name in names:
                i = names.index(name)
                shapes.append((meshes.geometryObjects[i].geometry, geometry_data.oMg[i]))
            elif name == "spacecraft" and box is not None:
                shapes.append((coal.Box(*(2.0 * box.half)), pin.SE3(box.axes, box.centre)))
        if len(shapes) < 2:
            out.append(None)
            continue
        request, result = coal.DistanceRequest(), coal.DistanceResult()
        (s1, m1), (s2, m2) = shapes
        coal.distance(s1, coal.Transform3s(m1), s2, coal.Transform3s(m2), request, result)
        value = float(result.min_distance)
        out.append(value if value > 0.0 else None)
    return out
