"""Placements of the arm's joint frames in the base frame, for any batch of configurations.

The same recursion as Pinocchio's forward kinematics (``oMi = oMparent * placement *
joint motion``) on numpy arrays of shape (B, ...), with the only Python loop over the joints.
Everything is relative to the base frame (the root joint's frame, or the world for a fixed
base), so nothing depends on the base's pose.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jerkplan.robot.chain import Chain

FloatArray = NDArray[np.float64]


def axis_rotations(axis: FloatArray, angle: FloatArray) -> FloatArray:
    """Rotations by ``angle`` (B,) rad about the unit ``axis`` (3,): shape (B, 3, 3)."""
    x, y, z = axis
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.asarray(np.eye(3) + s * K + (1.0 - c) * (K @ K))


def joint_frames(chain: Chain, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Every arm joint frame in the base frame at configurations ``q`` (B, n).

    Returns:
        rotations (B, n, 3, 3) and origins (B, n, 3), m.
    """
    B, n = q.shape
    R = np.empty((B, n, 3, 3))
    p = np.empty((B, n, 3))
    for k in range(n):
        parent = int(chain.parent[k])
        if parent < 0:
            R_parent = np.broadcast_to(np.eye(3), (B, 3, 3))
            p_parent = np.zeros((B, 3))
        else:
            R_parent, p_parent = R[:, parent], p[:, parent]
        placed = R_parent @ chain.place_rot[k]  # (B, 3, 3)
        origin = p_parent + R_parent @ chain.place_pos[k]
        if chain.revolute[k]:
            R[:, k] = placed @ axis_rotations(chain.axis[k], q[:, k])
            p[:, k] = origin
        else:
            R[:, k] = placed
            p[:, k] = origin + (placed @ chain.axis[k]) * q[:, k, None]
    return R, p
