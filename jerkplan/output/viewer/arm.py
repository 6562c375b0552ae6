"""The arm as the viewer draws it: the URDF's visual meshes on their frames, when it has any.

`arm_scene` adds to the scene document (:mod:`jerkplan.output.viewer.scene`), for a robot
whose URDF has ``<visual>`` elements (:mod:`jerkplan.output.viewer.visuals`):

- ``meshes``: per element ``name``, ``frame`` (the index into ``points`` of the frame that
  carries it: 0 the base frame, k the k-th joint's), ``color`` (RGBA, 0..1), ``vertex_count``
  V, ``triangle_count`` T, ``vertices`` (V x 3 little-endian float32, m, in that frame) and
  ``triangles`` (T x 3 little-endian uint32), both base64;
- ``frame_rotations``: (N, n + 1, 4), the attitude of each of those frames (the base frame
  and the n joint frames, as ``points[:, :n + 1]``) as a unit quaternion [x, y, z, w],
  inertial from frame axes, at the kept samples; consecutive ones in the same hemisphere.

A robot without visuals gets neither (the page draws a cylinder per link); one whose visuals
cannot be read gets ``arm_note`` instead, saying why, and cylinders.
"""

from __future__ import annotations

import base64
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.output.plots.motion_data import result_robot
from jerkplan.output.result_data import ResultData
from jerkplan.output.viewer.visuals import VisualMesh, visual_meshes
from jerkplan.robot.chain import root_joint_id
from jerkplan.robot.configuration import pin_configuration
from jerkplan.robot.model import Robot

FloatArray = NDArray[np.float64]

ROTATION_DIGITS = 9
"""Decimals kept of each quaternion entry (1e-9 rad; 1e-9 m a metre from the frame)."""


def frame_rotations(robot: Robot, q: FloatArray, base_pose: FloatArray | None) -> FloatArray:
    """Shape (N, n + 1, 4): the base frame's and each arm joint frame's attitude (unit
    quaternion [x, y, z, w], inertial from frame axes) for joint positions ``q`` (N, n) and
    base poses ``base_pose`` (N, 7) [px, py, pz, qx, qy, qz, qw] (None: a fixed base).
    Each quaternion's sign is chosen nearest to the previous sample's.

    A Python loop over the N samples with Pinocchio (a page, not a hot path: ~10 us each).
    """
    model = robot.model
    data = model.createData()
    root = root_joint_id(robot.base)
    joints = range(root, root + robot.n_joints + 1)
    count = int(np.shape(q)[0])
    out = np.empty((count, robot.n_joints + 1, 4))
    for i in range(count):
        pose = None if base_pose is None else pin.XYZQUATToSE3(np.asarray(base_pose[i], float))
        pin.forwardKinematics(model, data, pin_configuration(robot, np.asarray(q[i], float), pose))
        for k, j in enumerate(joints):
            out[i, k] = pin.Quaternion(data.oMi[j].rotation).coeffs()
    flips = np.einsum("nkc,nkc->nk", out[1:], out[:-1]) < 0.0  # against the previous sample
    signs = np.cumprod(np.where(flips, -1.0, 1.0), axis=0)
    out[1:] *= signs[..., None]
    return out


def _b64(values: NDArray[Any], dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(values, dtype=dtype).tobytes()).decode("ascii")


def mesh_document(mesh: VisualMesh) -> dict[str, Any]:
    """One entry of the scene's ``meshes`` (module docstring)."""
    return {
        "name": mesh.name,
        "frame": mesh.frame,
        "color": [round(c, 4) for c in mesh.color],
        "vertex_count": int(mesh.mesh.vertices.shape[0]),
        "triangle_count": int(mesh.mesh.triangles.shape[0]),
        "vertices": _b64(mesh.mesh.vertices, "<f4"),
        "triangles": _b64(mesh.mesh.triangles, "<u4"),
    }


def arm_scene(result: ResultData, keep: NDArray[np.intp]) -> dict[str, Any]:
    """The keys the arm's meshes add to the scene of ``result`` at samples ``keep`` (module
    docstring): none for a robot without visuals, ``arm_note`` if they cannot be read."""
    robot = result_robot(result)
    example = None if result.document is None else result.document.config.robot.example
    try:
        meshes = visual_meshes(robot, example)
    except (ValueError, RuntimeError) as exc:
        return {"arm_note": f"the URDF's visual meshes cannot be read ({exc}): links drawn"}
    if not meshes:
        return {}
    pose = None
    if robot.base != "fixed":
        assert result.base_position is not None and result.base_quaternion is not None
        pose = np.concatenate([result.base_position, result.base_quaternion], axis=1)[keep]
    rotations = frame_rotations(robot, result.q[keep], pose)
    return {
        "meshes": [mesh_document(m) for m in meshes],
        "frame_rotations": np.round(rotations, ROTATION_DIGITS).tolist(),
    }
