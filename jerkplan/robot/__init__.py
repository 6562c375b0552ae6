"""The robot and its free-floating dynamics: loading, batched dynamics, Pinocchio reference."""

from jerkplan.robot.batch import (
    BatchDynamics,
    DynamicsWorkspace,
    base_attitude,
    base_velocity,
    free_floating_dynamics,
)
from jerkplan.robot.catalog import RobotEntry, list_robots
from jerkplan.robot.loading import load_robot, load_urdf
from jerkplan.robot.model import Robot
from jerkplan.robot.pinocchio_dynamics import SampleDynamics, generalized_jacobian, sample_dynamics
from jerkplan.robot.report import MotionReport, motion_report

__all__ = [
    "BatchDynamics",
    "DynamicsWorkspace",
    "MotionReport",
    "Robot",
    "RobotEntry",
    "SampleDynamics",
    "base_attitude",
    "base_velocity",
    "free_floating_dynamics",
    "generalized_jacobian",
    "list_robots",
    "load_robot",
    "load_urdf",
    "motion_report",
    "sample_dynamics",
]
