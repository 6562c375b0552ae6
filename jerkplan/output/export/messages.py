"""ROS 2 and MoveIt messages of a trajectory, as the YAML ``ros2 topic pub`` and ``ros2 action
send_goal`` take.

Points lie on a uniform grid of the chosen rate (the end appended when it is off the grid:
`jerkplan.output.export.reinterpolation.grid_times`), with the exact positions, velocities
and accelerations of the polynomials; effort stays empty (a position-controlled arm
ignores it). Field names and nesting follow the message definitions of every ROS 2 release
since Foxy (trajectory_msgs/JointTrajectory, control_msgs/FollowJointTrajectory's goal,
moveit_msgs/RobotTrajectory); a goal's fields that are not set take their defaults.
"""

from __future__ import annotations

from typing import Any

from jerkplan.output.export.polynomials import Polynomials
from jerkplan.output.export.reinterpolation import grid_times

Message = dict[str, Any]


def duration(seconds: float) -> Message:
    """A builtin_interfaces/Duration: whole seconds and nanoseconds (rounded to 1 ns)."""
    sec, nanosec = divmod(round(seconds * 1e9), 1_000_000_000)
    return {"sec": sec, "nanosec": nanosec}


def joint_trajectory(polynomials: Polynomials, rate: float) -> Message:
    """trajectory_msgs/JointTrajectory on the ``rate`` Hz grid; the header's stamp 0 means
    "start now" to a joint trajectory controller."""
    times = grid_times(polynomials.duration, rate)
    columns = [polynomials.evaluate(times, order) for order in range(3)]  # each (N, n)
    points = [
        {
            "positions": columns[0][i].tolist(),
            "velocities": columns[1][i].tolist(),
            "accelerations": columns[2][i].tolist(),
            "effort": [],
            "time_from_start": duration(float(t)),
        }
        for i, t in enumerate(times)
    ]
    return {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
        "joint_names": list(polynomials.joint_names),
        "points": points,
    }


def follow_joint_trajectory_goal(polynomials: Polynomials, rate: float) -> Message:
    """A control_msgs/FollowJointTrajectory goal: the trajectory, the controller's default
    tolerances (empty lists) and no goal time tolerance."""
    return {
        "trajectory": joint_trajectory(polynomials, rate),
        "path_tolerance": [],
        "goal_tolerance": [],
        "goal_time_tolerance": {"sec": 0, "nanosec": 0},
    }


def robot_trajectory(polynomials: Polynomials, rate: float) -> Message:
    """A moveit_msgs/RobotTrajectory: the joint trajectory, an empty multi-DOF one (the
    free-floating base is not commanded)."""
    return {
        "joint_trajectory": joint_trajectory(polynomials, rate),
        "multi_dof_joint_trajectory": {
            "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
            "joint_names": [],
            "points": [],
        },
    }


def points(message: Message) -> int:
    """The number of trajectory points in a message of this module."""
    for key in ("trajectory", "joint_trajectory"):
        if key in message:
            return points(message[key])
    return len(message["points"])


__all__ = [
    "duration",
    "follow_joint_trajectory_goal",
    "joint_trajectory",
    "points",
    "robot_trajectory",
]
