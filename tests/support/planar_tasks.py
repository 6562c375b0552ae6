"""The paper task of configs/planar2dof.yaml with other limits (the bound, polish, restore and
solve tests), and known points of the torque-bound config."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem

REPO = Path(__file__).resolve().parents[2]
URDF = REPO / "robots" / "planar2dof.urdf"
CONFIG = REPO / "configs" / "planar2dof.yaml"


def write_problem(
    folder: Path,
    limits: str,
    *,
    name: str = "problem",
    search: str = "",
    objective: str = "segment-peak-sum",
    kinematic_only: bool = False,
    durations: str = "[2, 2, 2]",
) -> Problem:
    """The paper task of configs/planar2dof.yaml with other limits, written and loaded.

    ``limits`` and ``search`` are YAML bodies indented by two spaces. With ``kinematic_only``
    the robot is a copy of planar2dof.urdf without effort and velocity limits, so that no
    torque or velocity limit is implied by the URDF.
    """
    urdf = URDF
    if kinematic_only:
        urdf = folder / "planar2dof_free.urdf"
        text = re.sub(
            r'effort="[^"]*" velocity="[^"]*"', 'effort="0" velocity="0"', URDF.read_text()
        )
        urdf.write_text(text)
    body = (
        f"robot:\n  urdf: {urdf}\n  base: free-flyer\n  end_effector: end_effector\n"
        'task:\n  start: {q: ["pi/18", "pi/25"]}\n  goal:  {q: ["4*pi/3", "6*pi/5"]}\n'
        f"  knots: 2\n  durations: {durations}\n"
        f"limits:\n{limits}"
        + (f"search:\n{search}" if search else "")
        + f"objective: {objective}\nsampling:\n  per_segment: 50\n"
    )
    path = folder / f"{name}.yaml"
    path.write_text(body)
    return load_problem(path)


FREE_LIMITS = '  q: {lower: "-2*pi", upper: "2*pi"}\n'
FREE_SEARCH = "  v: {lower: -3.0, upper: 3.0}\n"
KINEMATIC_LIMITS = '  q: {lower: "-2*pi", upper: "2*pi"}\n  v: 1.2\n  a: 1.0\n'


INSIDE_START = np.array(
    [
        1.0603656282956404,
        0.9777363914110841,
        3.3100019317733604,
        2.9640445519258964,
        1.0033656466233654,
        0.9358456102013963,
        1.0151243313825675,
        0.8935882649048386,
    ]
)
"""The GA best of seed 1 on configs/planar2dof.yaml under the GA's screening rule
(objective 2.5105954): inside every limit at every instant, short of the optimum."""

CONTINUOUS_OPTIMUM = 2.5090373877
"""configs/planar2dof.yaml with every limit held at every instant: the polish's optimum from
INSIDE_START (and from ``solve``), 0.028 % above the grid optimum 2.5083415."""
