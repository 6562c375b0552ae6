"""One robot described before a problem file is written: joints, limits, links, mass.

`describe_robot` loads a robot of the catalog (a bundled URDF's stem or an example-robot-data
name) or a URDF path as a problem file would (fixed root: the arm alone) and says what a
problem file can refer to: the joint names and the URDF's limits (which fill a problem's
unset limits), the links an ``end_effector`` may name, and the one used when it names none.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from jerkplan.errors import InputError
from jerkplan.robot.catalog import bundled_folder, list_robots
from jerkplan.robot.examples import EXAMPLES, INSTEAD, LOCKED, example_urdf
from jerkplan.robot.loading import load_urdf


@dataclass(frozen=True)
class JointInfo:
    """One plannable joint: kind (revolute, continuous or prismatic) and the URDF's limits,
    +-inf where it sets none: position rad (m), |velocity| rad/s (m/s), |effort| N m (N)."""

    name: str
    kind: str
    lower: float
    upper: float
    velocity: float
    effort: float


@dataclass(frozen=True)
class RobotDescription:
    """A robot as a problem file sees it.

    Attributes:
        name: the catalog name or the URDF path given. entry: the problem file's
            ``robot:`` line for it (``example: ur5`` or ``urdf: PATH``). robot_name: the
            URDF's. path: the URDF read. joints: the plannable joints, model order.
        locked: joints welded at a fixed position before planning (example robots whose
            fingers or base are not planned), name -> position.
        links: every link (BODY frame), model order; end_effector: the default, the last
            link, used when the problem file names none. mass: kg, every link of the arm.
    """

    name: str
    entry: str
    robot_name: str
    path: Path
    joints: tuple[JointInfo, ...]
    locked: dict[str, float]
    links: tuple[str, ...]
    end_effector: str
    mass: float

    @property
    def end_effector_like(self) -> tuple[str, ...]:
        """Links named like an end effector (``end_effector``, ``tool``, ``tcp``, ``ee_link``,
        ``hand``), model order: where the default (the last link) is a finger, the one a
        problem file likely wants in ``robot.end_effector``."""
        marks = ("end_effector", "tool", "tcp", "ee_link", "hand")
        return tuple(link for link in self.links if any(m in link.lower() for m in marks))


def _resolve(name: str) -> tuple[Path, str, dict[str, float]]:
    """The URDF, the problem file entry and the locked joints of ``name``."""
    bundled = bundled_folder() / f"{name}.urdf"
    if name in EXAMPLES:
        path = example_urdf(name)
        if path is None:
            raise InputError(f"example robot {name!r} is not installed", field="NAME")
        return path, f"example: {name}", dict(LOCKED.get(name, {}))
    if bundled.is_file():
        return bundled, f"urdf: {bundled}", {}
    given = Path(name)
    if given.suffix.lower() == ".urdf" and given.is_file():
        return given.resolve(), f"urdf: {given.resolve()}", {}
    known = ", ".join(entry.name for entry in list_robots())
    raise InputError(
        f"no robot {name!r}: expected a name from `jerkplan robots` ({known}) or a URDF file",
        field="NAME",
    )


def describe_robot(name: str) -> RobotDescription:
    """Load ``name`` (catalog name or URDF path) and describe it.

    Raises:
        InputError: an unknown name, or a robot that does not load (with the reason, and the
            example to use instead where there is one).
    """
    path, entry, locked = _resolve(name)
    try:
        robot = load_urdf(path, base="fixed", locked=locked, field="NAME")
    except InputError as exc:
        instead = INSTEAD.get(name)
        hint = f"; use {instead!r}" if instead else ""
        raise InputError(f"{name}: {exc.message}{hint}", field="NAME") from None
    model = robot.model
    joints = []
    for k, joint in enumerate(robot.joint_names):
        shortname = model.joints[model.getJointId(joint)].shortname()
        kind = (
            "continuous"
            if robot.continuous[k]
            else "prismatic"
            if "P" in shortname.removeprefix("JointModel")[:2]
            else "revolute"
        )
        joints.append(
            JointInfo(
                joint,
                kind,
                float(robot.q_lower[k]),
                float(robot.q_upper[k]),
                float(robot.v_limit[k]),
                float(robot.tau_limit[k]),
            )
        )
    links = tuple(str(f.name) for f in model.frames if f.type == pin.FrameType.BODY)
    mass = float(np.sum([inertia.mass for inertia in model.inertias]))
    return RobotDescription(
        name=name,
        entry=entry,
        robot_name=robot.name,
        path=path,
        joints=tuple(joints),
        locked=locked,
        links=links,
        end_effector=robot.ee_frame_name,
        mass=mass,
    )
