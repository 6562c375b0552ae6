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


def _times(R: FloatArray, M: FloatArray) -> FloatArray:
    """``R @ M`` for a stack R (B, 3, 3) and one M (3, 3), as one BLAS product."""
    return np.asarray((R.reshape(-1, 3) @ M).reshape(R.shape))


def joint_frames(chain: Chain, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Every arm joint frame in the base frame at configurations ``q`` (B, n).

    A revolute joint's rotation ``exp(angle K)`` is ``I + sin K + (1 - cos) K^2``, so the
    frame is ``P + sin (P K) + (1 - cos) (P K^2)`` with ``P`` the placed parent frame: every
    product is of a stack by a constant matrix.

    Returns:
        rotations (B, n, 3, 3) and origins (B, n, 3), m.
    """
    B, n = q.shape
    R = np.empty((B, n, 3, 3))
    p = np.empty((B, n, 3))
    for k in range(n):
        parent = int(chain.parent[k])
        if parent < 0:
            placed = np.broadcast_to(chain.place_rot[k], (B, 3, 3))
            origin = np.broadcast_to(chain.place_pos[k], (B, 3))
        else:
            R_parent, p_parent = R[:, parent], p[:, parent]
            placed = _times(R_parent, chain.place_rot[k])
            origin = p_parent + (R_parent.reshape(-1, 3) @ chain.place_pos[k]).reshape(B, 3)
        if chain.revolute[k]:
            x, y, z = chain.axis[k]
            K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
            s, c = np.sin(q[:, k])[:, None, None], np.cos(q[:, k])[:, None, None]
            R[:, k] = placed + s * _times(placed, K) + (1.0 - c) * _times(placed, K @ K)
            p[:, k] = origin
        else:
            R[:, k] = placed
            p[:, k] = origin + (placed.reshape(-1, 3) @ chain.axis[k]).reshape(B, 3) * q[:, k, None]
    return R, p
