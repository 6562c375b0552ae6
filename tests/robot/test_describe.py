"""`jerkplan robots NAME` against the URDF read independently (xml.etree)."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import pytest
from typer.testing import CliRunner

from jerkplan.api import describe_robot
from jerkplan.cli.app import app


def _urdf_joints(path: str) -> dict[str, dict[str, float | str]]:
    """Movable joints of a URDF: type and <limit> attributes (absent: +-inf)."""
    joints = {}
    for joint in ET.parse(path).getroot().findall("joint"):  # not a <transmission>'s
        kind = joint.get("type", "")
        if kind in ("fixed", "floating", "planar"):
            continue
        limit = joint.find("limit")
        attributes = {} if limit is None else limit.attrib
        joints[joint.get("name", "")] = {
            "type": kind,
            "lower": float(attributes.get("lower", -math.inf)),
            "upper": float(attributes.get("upper", math.inf)),
            "velocity": float(attributes.get("velocity", math.inf)),
            "effort": float(attributes.get("effort", math.inf)),
        }
    return joints


@pytest.mark.parametrize("name", ["planar2dof", "ur5", "kinova"])
def test_the_joints_and_limits_are_the_urdfs(name: str) -> None:
    robot = describe_robot(name)
    urdf = _urdf_joints(str(robot.path))
    assert [j.name for j in robot.joints] == [
        n for n in urdf if n in {j.name for j in robot.joints}
    ]
    for joint in robot.joints:
        expected = urdf[joint.name]
        assert joint.kind == expected["type"]
        if joint.kind != "continuous":
            assert (joint.lower, joint.upper) == (expected["lower"], expected["upper"])
        # 0 in a URDF means "no limit" to jerkplan
        for key in ("velocity", "effort"):
            want = expected[key]
            assert getattr(joint, key) == (math.inf if want == 0 else want)
    assert robot.end_effector == robot.links[-1]  # the default: the last link


def test_a_finger_default_points_at_the_link_named_like_an_end_effector() -> None:
    run = CliRunner().invoke(app, ["robots", "kinova"])
    assert run.exit_code == 0, run.output
    assert "default end effector: j2s6s200_link_finger_tip_2" in run.stdout
    assert "links named like one: j2s6s200_end_effector" in " ".join(run.stdout.split())


def test_json_describes_the_robot() -> None:
    run = CliRunner().invoke(app, ["robots", "ur5", "--json"])
    assert run.exit_code == 0, run.output
    document = json.loads(run.stdout)
    assert document["entry"] == "example: ur5" and document["end_effector"] == "tool0"
    assert document["joints"][0]["name"] == "shoulder_pan_joint"


@pytest.mark.parametrize(("name", "says"), [("nope", "no robot 'nope'"), ("panda", "panda_arm")])
def test_an_unknown_or_unloadable_robot_exits_2_naming_it(name: str, says: str) -> None:
    run = CliRunner().invoke(app, ["robots", name])
    assert run.exit_code == 2, run.output
    assert says in run.stderr and "Traceback" not in run.output
