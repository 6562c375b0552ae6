"""The data the 3-D viewer plays: the robot's points along the motion, as one JSON document.

Everything comes from :func:`~jerkplan.output.plots.motion_data.motion_from_result`, the
forward kinematics that ``motion.png`` draws: Pinocchio's joint and end-effector frame
placements at each sample of the trajectory CSV, composed with the base pose the CSV records
(the free-floating base's position and attitude). Inertial frame, metres, seconds.

The document (``SCENE_FORMAT``, version ``SCENE_VERSION``), N samples, P = n + 2 points:

- ``times``: (N,) s, non-decreasing (a knot time appears twice, the same pose);
- ``points``: (N, P, 3) m: the base frame origin, the n arm joint frame origins (model
  order), the end-effector frame origin; ``labels``: (P,) their names;
- ``links``: pairs of point indices drawn as links (each joint frame to its children, the
  last one to the end effector);
- ``base_rotation``: (N, 9), the base attitude (inertial from base axes), row-major;
- ``box``: the base body (root link plus spacecraft) as its uniform inertia box in base axes
  (``size`` (3,) m, ``axes`` (3, 3) columns, ``centre`` (3,) m), or null;
- ``com``: (3,) m, the system's centre of mass at the start;
- ``meshes`` and ``frame_rotations`` where the URDF has visual meshes (see
  :mod:`jerkplan.output.viewer.arm`), else a cylinder per link is drawn;
- ``knot_times``, ``worst`` (each limit's worst instant from result.json's ``limits.*.peak``),
  and what the page prints: robot, status, objective, joint names.

A result of more than ``MAX_SAMPLES`` samples keeps that many, evenly spread, first and last
included (the page interpolates between the samples it has).
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from jerkplan.output.plots.motion_data import BREAK, RobotMotion, motion_from_result
from jerkplan.output.result_data import ResultData
from jerkplan.output.viewer.arm import arm_scene

SCENE_FORMAT = "jerkplan-motion"
SCENE_VERSION = 1
MAX_SAMPLES = 4000
"""Most samples a page holds (about 0.3 MB of JSON a sample per 100 points)."""
DIGITS = 12
"""Decimals kept of every length (1e-12 m) and rotation entry; times are kept exact."""


def link_pairs(chain: tuple[int, ...]) -> list[tuple[int, int]]:
    """The consecutive point pairs of a polyline index list (``BREAK`` lifts the pen)."""
    return [(a, b) for a, b in itertools.pairwise(chain) if BREAK not in (a, b)]


def kept_samples(count: int, most: int | None = None) -> np.ndarray[Any, np.dtype[np.intp]]:
    """Indices of the samples a page keeps, increasing: all of ``count``, or ``most``
    (default `MAX_SAMPLES`) evenly spread, the first and the last among them."""
    most = MAX_SAMPLES if most is None else most
    if count <= most:
        return np.arange(count)
    return np.unique(np.round(np.linspace(0, count - 1, most)).astype(np.intp))


def _rounded(values: Any) -> Any:
    return np.round(np.asarray(values, dtype=np.float64), DIGITS).tolist()


def _labels(joint_names: tuple[str, ...], count: int) -> list[str]:
    """The names of the ``count`` points: base, the joints, end effector."""
    inner = (
        list(joint_names)
        if len(joint_names) == count - 2
        else [f"joint {k + 1}" for k in range(count - 2)]
    )
    return ["base", *inner, "end effector"]


def _worst(result: ResultData) -> list[dict[str, Any]]:
    """Each limit's worst instant (``limits.<kind>.peak`` of result.json), earliest first."""
    document = result.document
    if document is None:
        return []
    marks = [
        {
            "kind": kind,
            "channel": entry.peak.channel,
            "time": entry.peak.time,
            "margin": entry.worst_margin,
            "unit": entry.unit,
            "violated": entry.violated,
        }
        for kind, entry in document.limits.items()
        if entry.peak is not None and np.isfinite(entry.peak.time)
    ]
    return sorted(marks, key=lambda mark: (mark["time"], mark["kind"]))


def scene_of(motion: RobotMotion, result: ResultData) -> dict[str, Any]:
    """The viewer's document (see the module) of ``motion``, the motion of ``result``."""
    keep = kept_samples(motion.times.size)
    document = result.document
    box = motion.box
    objective = None
    if document is not None:
        objective = {"kind": document.objective.kind, "value": document.objective.value}
    return {
        "format": SCENE_FORMAT,
        "version": SCENE_VERSION,
        "robot": motion.robot_name,
        "status": None if document is None else document.status,
        "objective": objective,
        "joint_names": list(result.joint_names),
        "labels": _labels(result.joint_names, motion.points.shape[1]),
        "times": motion.times[keep].tolist(),  # exact: the CSV's instants
        "points": _rounded(motion.points[keep]),
        "links": link_pairs(motion.chain),
        "base_rotation": _rounded(motion.base_rotation[keep].reshape(-1, 9)),
        "box": None
        if box is None
        else {
            "size": _rounded(box.size),
            "axes": _rounded(box.axes),
            "centre": _rounded(box.centre),
        },
        "com": _rounded(motion.com[0]),
        "knot_times": _rounded(motion.knot_times),
        "worst": _worst(result),
        "planar": motion.planar,
        "fixed_base": motion.fixed_base,
    }


def scene_from_result(result: ResultData) -> dict[str, Any]:
    """The viewer's document of a result (robot rebuilt from its result.json), with the
    arm's visual meshes where its URDF has them (:mod:`jerkplan.output.viewer.arm`).

    Raises:
        InputError: the motion cannot be computed (no result.json, a robot that no longer
            loads, no base pose columns): see
            :func:`~jerkplan.output.plots.motion_data.missing_motion`.
    """
    motion = motion_from_result(result)
    document = scene_of(motion, result)
    document.update(arm_scene(result, kept_samples(motion.times.size)))
    return document
