"""Loading robots: roots, spacecraft, limits, end effector, and bad URDF input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jerkplan.errors import InputError
from jerkplan.robot.catalog import list_robots
from jerkplan.robot.examples import example_urdf
from jerkplan.robot.loading import load_robot, load_urdf
from jerkplan.robot.model import Robot
from jerkplan.robot.spec import RobotSpec, SpacecraftSpec
from tests.support.robot_helpers import PLANAR_URDF

PROBLEM = Path("/problems/p.yaml")

LINK = (
    '<link name="{n}"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" '
    'iyy="0.1" iyz="0" izz="0.1"/></inertial></link>'
)


def _urdf(tmp_path: Path, body: str, name: str = "bad.urdf") -> Path:
    p = tmp_path / name
    p.write_text(f'<?xml version="1.0"?>\n<robot name="r">\n{body}\n</robot>\n')
    return p


def _joint(name: str, kind: str, parent: str, child: str) -> str:
    limit = '<limit lower="-1" upper="1" effort="2" velocity="3"/>' if kind != "fixed" else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="1 0 0"/><axis xyz="0 0 1"/>{limit}</joint>'
    )


def _load(path: Path, **kw: object) -> Robot:
    return load_robot(RobotSpec(urdf=path, example=None, **kw), file=PROBLEM)  # type: ignore[arg-type]


def test_planar_robot_loads_with_its_limits_and_end_effector() -> None:
    r = load_robot(RobotSpec(urdf=PLANAR_URDF, example=None))
    assert r.joint_names == ("joint1", "joint2") and r.n_joints == 2
    assert r.ee_frame_name == "end_effector"
    np.testing.assert_allclose(r.q_upper, 2 * np.pi)
    assert np.all(np.isinf(r.v_limit)) and np.all(np.isinf(r.tau_limit))  # URDF's 0 = none
    assert np.all(r.model.gravity.vector == 0.0)
    assert r.model.nv == 8


def test_spacecraft_body_is_added_to_the_root_link() -> None:
    sc = SpacecraftSpec(500.0, np.diag([400.0, 400.0, 300.0]), np.array([0.0, 0.0, -1.0]))
    r = load_robot(RobotSpec(urdf=None, example="ur5", spacecraft=sc))
    bare = load_robot(RobotSpec(urdf=None, example="ur5"))
    assert r.model.inertias[1].mass == pytest.approx(bare.model.inertias[1].mass + 500.0)
    assert r.n_joints == 6 and r.ee_frame_name == "tool0"


@pytest.mark.parametrize(("base", "nv"), [("free-flyer", 13), ("planar", 10), ("fixed", 7)])
def test_root_joint_kinds(base: str, nv: int) -> None:
    r = load_robot(RobotSpec(urdf=None, example="panda_arm", base=base))  # type: ignore[arg-type]
    assert r.model.nv == nv and r.n_joints == 7


def test_panda_arm_locks_the_fingers_and_keeps_their_mass() -> None:
    arm = load_robot(RobotSpec(urdf=None, example="panda_arm"))
    path = example_urdf("panda")
    assert path is not None  # finger joint 2 mimics joint 1: lock it to load the other 8
    full = load_urdf(path, locked={"panda_finger_joint2": 0.04})
    assert full.n_joints == 8 and arm.n_joints == 7 and arm.joint_names == full.joint_names[:7]
    assert arm.model.nv == 13 and arm.ee_frame_name == "panda_hand_tcp"
    mass = sum(Y.mass for Y in arm.model.inertias)
    assert mass == pytest.approx(sum(Y.mass for Y in full.model.inertias))
    entries = {e.name: e for e in list_robots()}
    assert entries["panda_arm"].n_joints == 7


def test_continuous_joints_are_planned_as_unbounded_angles() -> None:
    r = load_robot(RobotSpec(urdf=None, example="double_pendulum_continuous"))
    assert r.continuous.all() and r.model.nq == 7 + 4
    assert np.all(np.isinf(r.q_lower)) and np.all(np.isinf(r.q_upper))


def test_missing_urdf_file(tmp_path: Path) -> None:
    with pytest.raises(InputError) as e:
        _load(tmp_path / "nope.urdf")
    assert e.value.field == "robot.urdf" and e.value.file == str(PROBLEM)
    assert "not found" in e.value.message


def test_malformed_xml_names_the_line(tmp_path: Path) -> None:
    p = tmp_path / "x.urdf"
    p.write_text('<?xml version="1.0"?>\n<robot name="r">\n<link name="a">\n</robot>\n')
    with pytest.raises(InputError) as e:
        _load(p)
    assert e.value.field == "robot.urdf" and "x.urdf:4" in e.value.message


def test_xml_that_is_not_a_urdf(tmp_path: Path) -> None:
    p = tmp_path / "y.urdf"
    p.write_text("<sdf/>")
    with pytest.raises(InputError, match="expected <robot>"):
        _load(p)


def test_urdf_that_pinocchio_cannot_parse(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    p = _urdf(tmp_path, LINK.format(n="a") + _joint("j", "revolute", "a", "missing"))
    with pytest.raises(InputError) as e:
        _load(p)
    assert e.value.field == "robot.urdf" and "not a valid URDF" in e.value.message
    assert capfd.readouterr().err == ""  # urdfdom's stderr noise is captured into the message


def test_unknown_example_lists_the_known_ones() -> None:
    with pytest.raises(InputError) as e:
        load_robot(RobotSpec(urdf=None, example="ur6"), file=PROBLEM)
    assert e.value.field == "robot.example" and "ur5" in e.value.message and "panda" in str(e.value)


def test_missing_end_effector_frame_lists_some_frames() -> None:
    with pytest.raises(InputError) as e:
        _load(PLANAR_URDF, end_effector="gripper")
    assert e.value.field == "robot.end_effector" and "link2" in e.value.message


@pytest.mark.parametrize("kind", ["floating", "planar"])
def test_multi_dof_arm_joints_are_rejected(tmp_path: Path, kind: str) -> None:
    body = LINK.format(n="a") + LINK.format(n="b") + _joint("j", kind, "a", "b")
    with pytest.raises(InputError) as e:
        _load(_urdf(tmp_path, body))
    assert e.value.field == "robot.urdf" and f"'{kind}'" in e.value.message


def test_a_joint_that_moves_no_mass_is_rejected(tmp_path: Path) -> None:
    body = LINK.format(n="a") + '<link name="b"/>' + _joint("j", "revolute", "a", "b")
    with pytest.raises(InputError) as e:
        _load(_urdf(tmp_path, body))
    assert e.value.field == "robot.urdf" and "'j' moves no mass" in e.value.message


def test_a_massless_leaf_frame_is_fine(tmp_path: Path) -> None:
    body = (
        LINK.format(n="a")
        + LINK.format(n="b")
        + '<link name="tip"/>'
        + _joint("j", "revolute", "a", "b")
        + _joint("t", "fixed", "b", "tip")
    )
    r = _load(_urdf(tmp_path, body))
    assert r.ee_frame_name == "tip"


def test_catalog_lists_bundled_and_example_robots() -> None:
    entries = {e.name: e for e in list_robots()}
    assert entries["planar2dof"].source == "bundled" and entries["planar2dof"].n_joints == 2
    assert entries["ur5"].n_joints == 6 and entries["panda_arm"].n_joints == 7
    # the full panda is listed with the reason it does not load: its mimic finger joint
    panda = entries["panda"]
    assert panda.n_joints is None and panda.problem is not None
    assert "'panda_finger_joint2'" in panda.problem and "mimic" in panda.problem
    assert panda.problem.endswith("use example 'panda_arm'")
    assert all(e.problem is None for e in entries.values() if e.name != "panda")


def test_example_panda_is_refused_for_its_mimic_joint() -> None:
    with pytest.raises(InputError) as e:
        load_robot(RobotSpec(urdf=None, example="panda"), file=PROBLEM)
    assert e.value.field == "robot.example" and e.value.exit_code == 2
    assert "panda.urdf:" in e.value.message and "'panda_finger_joint2'" in e.value.message
    assert e.value.message.endswith("use example 'panda_arm'")
    assert "\n" not in str(e.value)
