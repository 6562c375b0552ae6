"""The robot along a motion, sample by sample, for the motion picture and its animation.

Everything is in the inertial frame (the base frame at the start, as in the CSV's ``base_p*``
and ``base_q*`` columns), in metres, from Pinocchio's forward kinematics of the robot's model
at the base pose of the free-floating motion: the base attitude integrated from the
zero-momentum base rate (momentum conservation) and the base position that keeps the system's
centre of mass where it started (zero linear momentum), both integrated by
:func:`jerkplan.robot.report.integrate_base_pose`.

Two ways in: :func:`motion_from_result` (a result read from the files, or a command's
in-memory result; the robot is rebuilt from the problem recorded in result.json) and
:func:`motion_from_knots` (a problem and a decision vector, e.g. a point of a Pareto front).
"""

from __future__ import annotations

import functools
import itertools
import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast, get_args

import numpy as np
import pinocchio as pin

from jerkplan.errors import InputError
from jerkplan.output.plots._common import FloatArray
from jerkplan.output.result_data import ResultData
from jerkplan.planning.report import build_report
from jerkplan.problem.model import Problem
from jerkplan.robot.chain import root_joint_id
from jerkplan.robot.configuration import pin_configuration
from jerkplan.robot.loading import load_robot
from jerkplan.robot.model import Robot
from jerkplan.robot.spec import BaseKind, RobotSpec, SpacecraftSpec
from jerkplan.robot.vec3 import rotation_angle

__all__ = [
    "PLANAR_BAND",
    "InertiaBox",
    "RobotMotion",
    "inertia_box",
    "missing_motion",
    "motion_from_knots",
    "motion_from_result",
    "robot_motion",
]

#: A motion whose points all stay within this band of z [m], with the base turning about z
#: only, is drawn in its x-y plane.
PLANAR_BAND = 1e-9
BREAK = -1
"""In :attr:`RobotMotion.chain`: lift the pen (start a new polyline)."""


@dataclass(frozen=True)
class InertiaBox:
    """The box of uniform density with a body's mass and principal moments of inertia.

    With edges a, b, c along the principal axes, I_a = m (b^2 + c^2) / 12 (and cyclically),
    so a^2 = 6 (I_b + I_c - I_a) / m; a flat body (I_a + I_b = I_c) gives a plate (c = 0).

    Attributes:
        size: shape (3,), m, the edge lengths along ``axes``' columns.
        axes: shape (3, 3), the principal axes (columns, orthonormal, right-handed) in the
            body frame.
        centre: shape (3,), m, the body's centre of mass in the body frame.
    """

    size: FloatArray
    axes: FloatArray
    centre: FloatArray

    def corners(self, position: FloatArray, rotation: FloatArray) -> FloatArray:
        """The 8 corners, shape (N, 8, 3), m, for body poses ``position`` (N, 3) and
        ``rotation`` (N, 3, 3) in the inertial frame."""
        signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
        local = self.centre + (signs * (0.5 * self.size)) @ self.axes.T  # (8, 3) body frame
        return np.asarray(position[:, None, :] + np.einsum("nij,kj->nki", rotation, local))


ALIGN_TOL = 0.01
"""Draw the box along the body's own axes when that reproduces its inertia tensor to this
fraction of the trace (Frobenius norm): principal axes of nearly equal moments are
ill-conditioned (a near-cube's tilt would be noise), and the edge lengths are unchanged."""


def inertia_box(mass: float, inertia: FloatArray, centre: FloatArray) -> InertiaBox | None:
    """The uniform box of ``mass`` [kg] and rotational inertia ``inertia`` (3, 3) [kg m^2]
    about ``centre`` (3,) [m]; None for a massless body.

    The principal axes are ordered and signed to lie closest to the body's axes, and are the
    body's axes themselves within ``ALIGN_TOL``. An edge whose square comes out negative
    (principal moments that break the triangle inequality, which no real body does) is 0.
    """
    if not mass > 0.0:
        return None
    matrix = np.asarray(inertia, dtype=np.float64)
    sym = 0.5 * (matrix + matrix.T)
    moments, vectors = np.linalg.eigh(sym)
    order = max(
        itertools.permutations(range(3)), key=lambda p: sum(abs(vectors[i, p[i]]) for i in range(3))
    )
    moments, vectors = moments[list(order)], vectors[:, list(order)]
    vectors = vectors * np.where(np.diag(vectors) < 0.0, -1.0, 1.0)
    if np.linalg.det(vectors) < 0.0:
        vectors[:, 2] = -vectors[:, 2]
    aligned = float(np.linalg.norm(np.diag(moments) - sym)) <= ALIGN_TOL * float(np.trace(sym))
    squares = 6.0 * (float(moments.sum()) - 2.0 * moments) / float(mass)
    return InertiaBox(
        size=np.sqrt(np.clip(squares, 0.0, None)),
        axes=np.eye(3) if aligned else vectors,
        centre=np.asarray(centre, dtype=np.float64).copy(),
    )


@dataclass(frozen=True)
class RobotMotion:
    """A robot along one motion of N samples, as drawn (inertial frame, m, s).

    Attributes:
        robot_name: the robot.
        times: shape (N,), s, non-decreasing (a knot time appears twice).
        knot_times: shape (k,), s, the inter-knot times.
        points: shape (N, n + 2, 3), m: the base frame origin, the n arm joint frame
            origins (model order), the end-effector frame origin.
        chain: indices into ``points`` drawn as connected segments (the links: each joint
            frame to its children, the last one to the end effector); ``BREAK`` lifts the pen.
        base_rotation: shape (N, 3, 3), the base attitude (inertial from base axes).
        box: the base body (root link plus spacecraft) as its inertia box, in base axes, or
            None (a fixed base or a massless root).
        com: shape (N, 3), m, the system's centre of mass (fixed for a free-floating base).
        planar: the whole motion stays in the x-y plane and the base turns about z only.
        fixed_base: the robot's base is welded to the inertial frame (no box, the centre of
            mass moves with the arm).
    """

    robot_name: str
    times: FloatArray
    knot_times: FloatArray
    points: FloatArray
    chain: tuple[int, ...]
    base_rotation: FloatArray
    box: InertiaBox | None
    com: FloatArray
    planar: bool
    fixed_base: bool = False

    @property
    def base_position(self) -> FloatArray:
        """Shape (N, 3), m: the base frame origin."""
        return self.points[:, 0]

    @property
    def end_effector(self) -> FloatArray:
        """Shape (N, 3), m: the end-effector frame origin."""
        return self.points[:, -1]

    def box_corners(self) -> FloatArray | None:
        """Shape (N, 8, 3), m: the base box's corners at every sample, or None."""
        if self.box is None:
            return None
        return self.box.corners(self.base_position, self.base_rotation)

    def base_turn(self) -> FloatArray:
        """Shape (N,), rad: the signed yaw change for a planar motion, else the rotation angle
        from the start attitude (0..pi), in the files' unit."""
        relative = np.einsum("ji,njk->nik", self.base_rotation[0], self.base_rotation)
        if self.planar:
            yaw = np.unwrap(np.arctan2(relative[:, 1, 0], relative[:, 0, 0]))
            return np.asarray(yaw)
        return np.asarray(rotation_angle(relative))

    def sample_at(self, instants: FloatArray) -> np.ndarray[tuple[int], np.dtype[np.intp]]:
        """Index of the sample nearest to each of ``instants`` (s), shape (K,) (the earlier
        one on a tie; at a knot the earlier segment's last sample, the same pose)."""
        t = np.asarray(instants, dtype=np.float64)
        after = np.clip(np.searchsorted(self.times, t, side="left"), 0, self.times.size - 1)
        before = np.clip(after - 1, 0, None)
        nearer = np.abs(self.times[before] - t) <= np.abs(self.times[after] - t)
        return np.where(nearer, before, after)


def _chain(parents: list[int]) -> tuple[int, ...]:
    """Polyline indices for segments parent -> child (``parents[c]`` of point c; -1 = none)."""
    out: list[int] = []
    for child, parent in enumerate(parents):
        if parent < 0:
            continue
        if not out or out[-1] != parent:
            if out:
                out.append(BREAK)
            out.append(parent)
        out.append(child)
    return tuple(out)


def robot_motion(
    robot: Robot,
    times: FloatArray,
    q: FloatArray,
    base_pose: FloatArray | None,
    knot_times: FloatArray,
) -> RobotMotion:
    """Forward kinematics of a sampled motion.

    Args:
        robot: the robot.
        times: shape (N,), s.
        q: shape (N, n), joint positions.
        base_pose: shape (N, 7), [px, py, pz, qx, qy, qz, qw] of the base frame in the
            inertial frame (the CSV's ``base_p*``, ``base_q*``), or None for a fixed base.
        knot_times: shape (k,), s.

    A Python loop over the N samples with Pinocchio (a figure, not a hot path: ~20 us a
    sample).
    """
    model = robot.model
    data = model.createData()
    root = root_joint_id(robot.base)
    joints = list(range(root + 1, model.njoints))
    n = len(joints)
    N = int(np.shape(q)[0])
    points = np.empty((N, n + 2, 3))
    rotation = np.empty((N, 3, 3))
    com = np.empty((N, 3))
    for i in range(N):
        pose = None if base_pose is None else pin.XYZQUATToSE3(np.asarray(base_pose[i], float))
        x = pin_configuration(robot, np.asarray(q[i], dtype=np.float64), pose)
        com[i] = np.asarray(pin.centerOfMass(model, data, x, False)).reshape(3)  # runs FK too
        pin.updateFramePlacement(model, data, robot.ee_frame_id)
        points[i, 0] = data.oMi[root].translation
        rotation[i] = data.oMi[root].rotation
        for k, j in enumerate(joints):
            points[i, 1 + k] = data.oMi[j].translation
        points[i, -1] = data.oMf[robot.ee_frame_id].translation
    # segment parents, as point indices: base origin 0, arm joint k -> 1 + k, end effector n + 1
    parents = [-1] + [int(p) + 1 for p in robot.chain.parent]
    ee_joint = int(model.frames[robot.ee_frame_id].parentJoint)
    parents.append(max(ee_joint - root, 0))
    ch = robot.chain
    box = inertia_box(ch.base_mass, ch.base_inertia, ch.base_com) if root > 0 else None
    z_still = float(np.ptp(points[..., 2])) <= PLANAR_BAND and float(np.ptp(com[:, 2])) <= (
        PLANAR_BAND
    )
    about_z = bool(np.all(np.abs(rotation[:, 2, :2]) <= PLANAR_BAND))
    return RobotMotion(
        robot_name=robot.name,
        times=np.asarray(times, dtype=np.float64),
        knot_times=np.asarray(knot_times, dtype=np.float64),
        points=points,
        chain=_chain(parents),
        base_rotation=rotation,
        box=box,
        com=com,
        planar=z_still and about_z,
        fixed_base=root == 0,
    )


def motion_from_knots(problem: Problem, x: FloatArray) -> RobotMotion:
    """The motion of decision vector ``x`` (D,) of ``problem``, on its sample grid.

    The base pose is the one the trajectory CSV records (``build_report``), so the picture of
    a point is the picture ``jerkplan plot`` draws from its written result.
    """
    report = build_report(problem, np.asarray(x, dtype=np.float64))
    pose = report.motion.base_pose if problem.robot.base != "fixed" else None
    return robot_motion(
        problem.robot, report.times, report.kinematics[0], pose, problem.spline.knot_times[1:-1]
    )


# --------------------------------------------------------------------------- from a result


def _robot_key(result: ResultData) -> tuple[str | None, str | None, str, str | None, str | None]:
    """The robot of result.json's config, as a hashable key for :func:`_load_robot`."""
    document = result.document
    assert document is not None
    robot = document.config.robot
    spacecraft = None if robot.spacecraft is None else json.dumps(robot.spacecraft)
    return robot.urdf, robot.example, robot.base, robot.end_effector, spacecraft


def missing_motion(result: ResultData) -> str | None:
    """Why the motion cannot be drawn, or None (then :func:`motion_from_result` works).

    The robot is rebuilt from result.json (its URDF or example robot must still load); a
    free-floating base needs the CSV's base pose columns.
    """
    if result.document is None:
        return "no result.json beside the CSV (the motion is drawn with the robot it records)"
    try:
        robot = result_robot(result)
    except InputError as exc:
        return f"the robot of result.json cannot be rebuilt ({exc.formatted()})"
    if robot.base != "fixed" and (result.base_position is None or result.base_quaternion is None):
        return no_pose(result)
    return None


def no_pose(result: ResultData) -> str:
    """Why a free-floating result has no base pose to draw."""
    blank = [g for g in ("base_p*", "base_q*") if g in result.blank]
    if blank:
        return f"the {' / '.join(blank)} columns of the CSV hold no numbers (all NaN)"
    return "no base_p* / base_q* columns in the CSV (the base pose of a free-floating robot)"


def result_robot(result: ResultData) -> Robot:
    """The robot recorded in the result's JSON (``config.robot``), loaded (and cached).

    Raises:
        InputError: no JSON, or its robot does not load (a URDF moved away, an unknown
            example), naming the JSON and the ``config.robot`` field.
    """
    if result.document is None:
        raise InputError(
            "no result.json beside the CSV; the motion needs the robot it names",
            file=result.json_path,
        )
    return _load_robot(*_robot_key(result), json_path=result.json_path)


@functools.lru_cache(maxsize=4)
def _load_robot(
    urdf: str | None,
    example: str | None,
    base: str,
    end_effector: str | None,
    spacecraft: str | None,
    *,
    json_path: Path,
) -> Robot:
    if base not in get_args(BaseKind):
        raise InputError(
            f"expected one of {', '.join(get_args(BaseKind))}, found {base!r}",
            file=json_path,
            field="config.robot.base",
        )
    body: SpacecraftSpec | None = None
    if spacecraft is not None:
        block = cast(Mapping[str, Any], json.loads(spacecraft))
        try:
            body = SpacecraftSpec(
                mass=float(block["mass"]),
                inertia=np.array(block["inertia"], dtype=np.float64).reshape(3, 3),
                com=np.array(block["com"], dtype=np.float64).reshape(3),
            )
        except (KeyError, TypeError, ValueError):
            raise InputError(
                "expected mass, inertia (3 x 3) and com (3)",
                file=json_path,
                field="config.robot.spacecraft",
            ) from None
    spec = RobotSpec(
        urdf=Path(urdf) if example is None and urdf is not None else None,
        example=example,
        base=cast(BaseKind, base),
        end_effector=end_effector,
        spacecraft=body,
    )
    try:
        return load_robot(spec, file=json_path)
    except InputError as exc:
        field = f"config.{exc.field}" if exc.field else "config.robot"
        raise InputError(exc.message, file=json_path, field=field) from None


def motion_from_result(result: ResultData) -> RobotMotion:
    """The motion of a result (read from files or held in memory), robot from its JSON.

    Raises:
        InputError: see :func:`missing_motion` (the same reasons, as an error).
    """
    reason = missing_motion(result)
    if reason is not None:
        file = result.json_path if result.document is not None else result.csv_path
        raise InputError(f"cannot draw the motion: {reason}", file=file)
    robot = result_robot(result)
    pose = None
    if robot.base != "fixed":
        assert result.base_position is not None and result.base_quaternion is not None
        pose = np.concatenate([result.base_position, result.base_quaternion], axis=1)
    return robot_motion(robot, result.time, result.q, pose, result.knot_times)
