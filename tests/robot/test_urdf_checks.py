"""URDF mutation corpus: each bad edit of robots/planar2dof.urdf is refused with a message that
names the file and line, the link or joint, the attribute and what was found."""

from __future__ import annotations

from pathlib import Path

import pytest

from jerkplan.errors import InputError
from jerkplan.robot.loading import load_robot, load_urdf
from jerkplan.robot.spec import RobotSpec
from tests.support.robot_helpers import PLANAR_URDF

PROBLEM = Path("/problems/p.yaml")
TEXT = PLANAR_URDF.read_text()


def _mutate(anchor: str, old: str, new: str) -> str:
    """TEXT with the first ``old`` after ``anchor`` replaced by ``new``."""
    i = TEXT.index(anchor)
    j = TEXT.index(old, i)
    return TEXT[:j] + new + TEXT[j + len(old) :]


L1, L2, BASE = '<link name="link1">', '<link name="link2">', '<link name="base">'
J1, J2 = '<joint name="joint1"', '<joint name="joint2"'

# (id, mutated text, words the message must contain)
CORPUS = [
    (
        "izz-comma",
        _mutate(L1, 'izz="0.33"', 'izz="0,25"'),
        ["link 'link1'", "<inertia izz>", "'0,25'"],
    ),
    (
        "ixx-inf",
        _mutate(BASE, 'ixx="3.335"', 'ixx="inf"'),
        ["link 'base'", "<inertia ixx>", "'inf'"],
    ),
    ("ixy-nan", _mutate(L2, 'ixy="0"', 'ixy="NaN"'), ["link 'link2'", "<inertia ixy>"]),
    ("iyy-underscore", _mutate(L2, 'iyy="0.25"', 'iyy="2_5"'), ["link 'link2'", "<inertia iyy>"]),
    ("mass-nan", _mutate(L2, 'value="3.0"', 'value="nan"'), ["link 'link2'", "<mass value>"]),
    (
        "mass-overflow",
        _mutate(L1, 'value="4.0"', 'value="1e999"'),
        ["link 'link1'", "<mass value>"],
    ),
    ("mass-negative", _mutate(L1, 'value="4.0"', 'value="-4.0"'), ["link 'link1'", ">= 0", "-4.0"]),
    ("mass-empty", _mutate(L1, 'value="4.0"', 'value=""'), ["link 'link1'", "<mass value>"]),
    (
        "com-short",
        _mutate(L1, 'xyz="0.5 0 0"', 'xyz="0.5 0"'),
        ["link 'link1'", "<origin xyz>", "3"],
    ),
    ("com-rpy-word", _mutate(L2, 'rpy="0 0 0"', 'rpy="0 0 pi"'), ["link 'link2'", "<origin rpy>"]),
    (
        "joint-xyz-nan",
        _mutate(J1, 'xyz="0.5 0 0"', 'xyz="0.5 0 nan"'),
        ["joint 'joint1'", "<origin xyz>"],
    ),
    (
        "joint-rpy-long",
        _mutate(J2, 'rpy="0 0 0"', 'rpy="0 0 0 0"'),
        ["joint 'joint2'", "<origin rpy>"],
    ),
    (
        "axis-zero",
        _mutate(J1, 'xyz="0 0 1"', 'xyz="0 0 0"'),
        ["joint 'joint1'", "<axis xyz>", "non-zero"],
    ),
    ("axis-tiny", _mutate(J2, 'xyz="0 0 1"', 'xyz="0 0 1e-13"'), ["joint 'joint2'", "<axis xyz>"]),
    ("axis-inf", _mutate(J2, 'xyz="0 0 1"', 'xyz="0 0 -inf"'), ["joint 'joint2'", "<axis xyz>"]),
    (
        "lower-inf",
        _mutate(J1, 'lower="-6.283185307179586"', 'lower="-inf"'),
        ["joint 'joint1'", "<limit lower>"],
    ),
    (
        "upper-nan",
        _mutate(J2, 'upper="6.283185307179586"', 'upper="nan"'),
        ["joint 'joint2'", "<limit upper>"],
    ),
    (
        "effort-comma",
        _mutate(J1, 'effort="0"', 'effort="1,5"'),
        ["joint 'joint1'", "<limit effort>", "'1,5'"],
    ),
    (
        "velocity-hex",
        _mutate(J2, 'velocity="0"', 'velocity="0x10"'),
        ["joint 'joint2'", "<limit velocity>"],
    ),
    (
        "mimic",
        _mutate(
            J2, '<axis xyz="0 0 1"/>', '<axis xyz="0 0 1"/><mimic joint="joint1" multiplier="1"/>'
        ),
        ["joint 'joint2'", "<mimic joint='joint1'>", "mimic joint"],
    ),
    (
        "entity-bomb",
        TEXT.replace(
            "<robot ",
            '<!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa">'
            '<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">]>\n<robot ',
            1,
        ),
        ["DOCTYPE"],
    ),
]


@pytest.mark.parametrize(("text", "words"), [c[1:] for c in CORPUS], ids=[c[0] for c in CORPUS])
def test_a_bad_urdf_edit_is_refused_naming_the_element(
    tmp_path: Path, text: str, words: list[str]
) -> None:
    path = tmp_path / "planar2dof.urdf"
    path.write_text(text)
    with pytest.raises(InputError) as e:
        load_robot(RobotSpec(urdf=path, example=None), file=PROBLEM)
    err = e.value
    assert err.exit_code == 2 and err.field == "robot.urdf" and err.file == str(PROBLEM)
    assert err.message.startswith(f"{path}:") and "\n" not in str(err)
    for w in words:
        assert w in err.message, (w, err.message)


def test_the_message_gives_the_line_of_the_offending_element(tmp_path: Path) -> None:
    text = _mutate(L1, 'izz="0.33"', 'izz="0,25"')
    line = 1 + text[: text.index('izz="0,25"')].count("\n")
    path = tmp_path / "r.urdf"
    path.write_text(text)
    with pytest.raises(InputError, match=f"r.urdf:{line}: link 'link1'"):
        load_urdf(path)


def test_unusual_but_valid_numbers_load(tmp_path: Path) -> None:
    text = _mutate(L1, 'izz="0.33"', 'izz="+.33e0"')
    text = text.replace('<axis xyz="0 0 1"/>', '<axis xyz="  0 0  1. "/>', 1)
    path = tmp_path / "r.urdf"
    path.write_text(text)
    assert load_urdf(path).n_joints == 2


def test_a_mimic_joint_that_is_fixed_or_locked_is_fine(tmp_path: Path) -> None:
    mimic = '<mimic joint="joint1"/>'
    fixed = TEXT.replace(
        '<origin xyz="1.0 0 0" rpy="0 0 0"/>\n  </joint>\n  <link name="end_effector"/>',
        f'<origin xyz="1.0 0 0" rpy="0 0 0"/>{mimic}\n  </joint>\n  <link name="end_effector"/>',
    )
    assert fixed != TEXT
    path = tmp_path / "fixed.urdf"
    path.write_text(fixed)
    assert load_urdf(path).n_joints == 2
    path = tmp_path / "locked.urdf"
    path.write_text(_mutate(J2, '<axis xyz="0 0 1"/>', f'<axis xyz="0 0 1"/>{mimic}'))
    assert load_urdf(path, locked={"joint2": 0.3}).joint_names == ("joint1",)
