"""Robots shipped by the example-robot-data wheel, found through its installed file list."""

from __future__ import annotations

import importlib.metadata
from functools import cache
from pathlib import Path

# name -> path under example-robot-data's ``robots/`` folder. Only fixed-base arms (or arm-like
# chains) whose joints are all 1-dof revolute, continuous or prismatic and that load cleanly,
# except ``panda``: its finger joint 2 mimics finger joint 1, which jerkplan does not model, so
# it is refused with that reason (``jerkplan robots`` lists it) and ``panda_arm`` is the Panda.
EXAMPLES: dict[str, str] = {
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "panda_arm": "panda_description/urdf/panda.urdf",
    "kinova": "kinova_description/robots/kinova.urdf",
    "xarm7": "xarm_description/urdf/xarm7.urdf",
    "z1": "z1_description/urdf/z1.urdf",
    "so100": "so_arm_description/urdf/so100.urdf",
    "so101": "so_arm_description/urdf/so101.urdf",
    "double_pendulum": "double_pendulum_description/urdf/double_pendulum.urdf",
    "double_pendulum_continuous": (
        "double_pendulum_description/urdf/double_pendulum_continuous.urdf"
    ),
    "asr_twodof": "asr_twodof_description/urdf/TwoDofs.urdf",
    "finger_edu": "finger_edu_description/robots/finger_edu.urdf",
    "talos_left_arm": "talos_data/robots/talos_left_arm.urdf",
}

# Joints an example keeps rigid at a fixed position (m or rad): they are welded to their parent
# link (``pin.buildReducedModel``), so their links' inertia stays but they are not planned.
# ``panda_arm`` is the Panda's 7 arm joints with the two finger joints locked open (0.04 m each,
# a pre-grasp hand), which also welds the mimic joint away.
LOCKED: dict[str, dict[str, float]] = {
    "panda_arm": {"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04},
}

# Examples the loader refuses (see EXAMPLES), and the example to name instead.
INSTEAD: dict[str, str] = {"panda": "panda_arm"}

_MARKER = "share/example-robot-data/robots/"


@cache
def robots_folder() -> Path | None:
    """The installed example-robot-data ``robots`` folder, or None if the wheel is absent."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    for f in dist.files or []:
        s = str(f).replace("\\", "/")
        i = s.find(_MARKER)
        if i >= 0:
            return Path(str(dist.locate_file(s[: i + len(_MARKER)]))).resolve()
    return None


def example_urdf(name: str) -> Path | None:
    """The URDF path of example ``name``, or None if the name or the file is unknown."""
    rel = EXAMPLES.get(name)
    folder = robots_folder()
    if rel is None or folder is None:
        return None
    path = folder / rel
    return path if path.is_file() else None
