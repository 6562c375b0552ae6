"""The ROS 2 and MoveIt exports against the message definitions of ROS 2 itself.

rosbags bundles the definitions of trajectory_msgs, std_msgs and builtin_interfaces for every
ROS 2 release; control_msgs' goal and moveit_msgs' RobotTrajectory are read from their
upstream .msg text (tests/data/ros). Each exported YAML is built into the typed message field
by field (an unknown field, a wrong type or a missing required part fails), serialised to CDR
as a ROS 2 node would send it, and read back.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from jerkplan.api import export_result
from jerkplan.output.export.polynomials import Polynomials
from jerkplan.output.result_reader import read_document

DEFINITIONS = Path(__file__).resolve().parents[2] / "data" / "ros"
TYPES = {
    "ros2": "trajectory_msgs/msg/JointTrajectory",
    "ros2-goal": "control_msgs/action/FollowJointTrajectory_Goal",
    "moveit": "moveit_msgs/msg/RobotTrajectory",
}
NUMPY = {"float64": np.float64, "float32": np.float32, "int32": np.int32, "uint32": np.uint32}
BASE_DEFAULT = {"string": "", "bool": False}


def _typestore(store: Stores) -> Typestore:
    typestore = get_typestore(store)
    for name, typename in [
        ("JointTolerance", "control_msgs/msg/JointTolerance"),
        ("FollowJointTrajectory_Goal", "control_msgs/action/FollowJointTrajectory_Goal"),
        ("RobotTrajectory", "moveit_msgs/msg/RobotTrajectory"),
    ]:
        text = (DEFINITIONS / f"{name}.msg").read_text()
        typestore.register(get_types_from_msg(text, typename))
    return typestore


def _build(typestore: Typestore, typename: str, value: Any, path: str) -> Any:
    """The typed message ``typename`` from a YAML mapping; fields it leaves out take defaults."""
    assert isinstance(value, dict), f"{path}: a mapping for {typename}, got {type(value)}"
    _, fields = typestore.fielddefs[typename]
    unknown = set(value) - {name for name, _ in fields}
    assert not unknown, f"{path}: {sorted(unknown)} are not fields of {typename}"
    kwargs = {
        name: _field(typestore, desc, value.get(name), f"{path}.{name}") for name, desc in fields
    }
    return typestore.types[typename](**kwargs)


def _field(typestore: Typestore, desc: Any, value: Any, path: str) -> Any:
    kind, detail = desc
    if kind.name == "NAME":
        return _build(typestore, detail, {} if value is None else value, path)
    if kind.name == "BASE":
        base = detail[0]
        if value is None:
            return BASE_DEFAULT.get(base, 0)
        if base == "string":
            assert isinstance(value, str), f"{path}: a string, got {value!r}"
        else:
            assert isinstance(value, int | float) and not isinstance(value, bool), path
            if base.startswith(("int", "uint")):
                assert isinstance(value, int), f"{path}: an integer, got {value!r}"
            if base.startswith("uint"):
                assert value >= 0, f"{path}: unsigned, got {value}"
        return value
    assert kind.name == "SEQUENCE", f"{path}: {kind} not expected in these messages"
    element, _ = detail
    items = [] if value is None else value
    assert isinstance(items, list), f"{path}: a list, got {type(items)}"
    if element[0].name == "BASE" and element[1][0] in NUMPY:
        numbers = [_field(typestore, element, v, f"{path}[]") for v in items]
        return np.array(numbers, dtype=NUMPY[element[1][0]])
    return [_field(typestore, element, v, f"{path}[{i}]") for i, v in enumerate(items)]


@pytest.mark.parametrize("store", [Stores.ROS2_HUMBLE, Stores.ROS2_JAZZY], ids=str)
@pytest.mark.parametrize("format", sorted(TYPES))
def test_the_export_is_the_message_ros_2_defines(
    bound_result: Path, format: str, store: Stores, tmp_path: Path
) -> None:
    written = export_result(bound_result, format, tmp_path / f"out-{format}.yaml", rate=20.0)
    message = yaml.safe_load(written.path.read_text())
    typestore = _typestore(store)
    built = _build(typestore, TYPES[format], message, format)
    again = typestore.deserialize_cdr(typestore.serialize_cdr(built, TYPES[format]), TYPES[format])
    trajectory = (
        built
        if format == "ros2"
        else getattr(built, "trajectory" if format == "ros2-goal" else "joint_trajectory")
    )
    back = (
        again
        if format == "ros2"
        else getattr(again, "trajectory" if format == "ros2-goal" else "joint_trajectory")
    )
    assert len(back.points) == len(trajectory.points) == written.points
    # the points are the exact polynomials at i / rate, and the last one is the goal
    polynomials = Polynomials.of(read_document(bound_result.with_suffix(".json")))
    times = np.array(
        [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in back.points]
    )
    np.testing.assert_allclose(np.diff(times)[:-1], 1 / 20.0, atol=1e-9)
    assert times[-1] == pytest.approx(polynomials.duration, abs=1e-9)
    for order, field in enumerate(["positions", "velocities", "accelerations"]):
        got = np.array([getattr(p, field) for p in back.points])
        np.testing.assert_allclose(got, polynomials.evaluate(times, order), atol=1e-9 * 10**order)
    assert list(back.joint_names) == list(polynomials.joint_names)
    document = read_document(bound_result.with_suffix(".json"))
    assert list(back.joint_names) == document.config.robot.joint_names  # the URDF's names
