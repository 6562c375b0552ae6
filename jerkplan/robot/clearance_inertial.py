"""Keep-out zones fixed in inertial space: how fast the base's motion moves the arm past them.

With zero linear and angular momentum, the system's centre of mass ``c`` stays fixed in
inertial space, so an arm point ``x`` (base frame, the body's point at the joints' ``q``) moves
in inertial space at ``R (w x (x - c) + dx/dt - dc/dt)``, ``R`` the base's rotation and ``w``
its angular velocity (base axes). Its speed is at most

    |w| (|x| + |c|) + |dx/dt| + |dc/dt|,

and each term is bounded by the joints' speeds with constants of the chain alone (lengths of
the links between joints, masses and inertias), never by sampling configurations:

- ``|dc/dt| <= sum_j com_rate[j] |qd_j|``: ``dc/dt = sum_k m_k dr_k/dt / M`` over the links'
  centres of mass ``r_k``, each moving at most ``lever_jk |qd_j|`` by joint ``j`` above it;
- ``|w| <= sum_j spin_rate[j] |qd_j|``: zero angular momentum about ``c`` is
  ``I_c w + sum_k (m_k (r_k - c) x dr_k/dt + J_k w_k) = 0`` (``w_k`` link k's angular velocity
  relative to the base), and ``I_c``, the whole system's inertia about ``c`` as if rigid, is
  at least the base body's own rotational inertia ``J_0`` (every other term of it is positive
  semi-definite), so ``|w| <= |sum_k ...| / lambda_min(J_0)``;
- ``|x|`` and ``|c|`` by the lengths of the chain from the base's origin.

`inertial_reach` adds these to a pair's reach (`jerkplan.robot.clearance`), so that the
clearance limit's rate bound between samples holds for inertial zones with the same rule.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jerkplan.robot.model import Robot

FloatArray = NDArray[np.float64]


def _ancestors(parent: NDArray[np.int64], k: int) -> list[int]:
    out = []
    while k >= 0:
        out.append(k)
        k = int(parent[k])
    return out


def point_levers(robot: Robot, joint: int, points: FloatArray) -> tuple[FloatArray, float]:
    """For points (m, 3) fixed to arm joint ``joint``'s frame: per arm joint j, a bound on how
    fast joint j moves them per unit speed (their largest distance from j's origin for a
    revolute joint, 1 for a prismatic one; 0 for joints not above), shape (n,); and a bound
    on their distance from the base frame's origin (m)."""
    chain = robot.chain
    out = np.zeros(chain.n)
    length = float(np.linalg.norm(points, axis=-1).max()) if points.size else 0.0
    for k in _ancestors(chain.parent, joint):
        if chain.revolute[k]:
            out[k] = length
        else:
            out[k] = 1.0
            extent = max(abs(robot.q_lower[k]), abs(robot.q_upper[k]))
            length += extent if np.isfinite(extent) else np.inf
        length += float(np.linalg.norm(chain.place_pos[k]))
    return out, length


def base_rates(robot: Robot) -> tuple[FloatArray, FloatArray, float]:
    """``com_rate`` (n,), m per rad, ``spin_rate`` (n,), 1, and ``com_extent`` (m): the
    module docstring's bounds on ``|dc/dt|``, ``|w|`` and ``|c|``; zeros for a fixed base."""
    chain = robot.chain
    n = chain.n
    if robot.base == "fixed":
        return np.zeros(n), np.zeros(n), 0.0
    total = chain.base_mass + float(chain.mass.sum())
    levers = np.zeros((n, n))  # [k, j]: link k's com per unit speed of joint j
    extents = np.zeros(n)
    above = np.zeros((n, n), dtype=bool)  # [k, j]: joint j is link k's or above it
    for k in range(n):
        levers[k], extents[k] = point_levers(robot, k, chain.com[k][None, :])
        above[k, _ancestors(chain.parent, k)] = True
    com_extent = (
        chain.base_mass * float(np.linalg.norm(chain.base_com)) + float(chain.mass @ extents)
    ) / total
    com_rate = chain.mass @ levers / total
    spread = np.linalg.norm(chain.inertia, ord=2, axis=(1, 2))  # (n,), kg m^2
    turning = above & chain.revolute[None, :]
    moment = (chain.mass * (extents + com_extent)) @ levers + spread @ turning
    smallest = float(np.linalg.eigvalsh(0.5 * (chain.base_inertia + chain.base_inertia.T))[0])
    spin_rate = moment / smallest if smallest > 0.0 else np.full(n, np.inf)
    return np.asarray(com_rate), np.asarray(spin_rate), float(com_extent)


def inertial_reach(robot: Robot, joint: int, start: FloatArray, end: FloatArray) -> FloatArray:
    """Per arm joint, m: how fast the base's motion, driven by that joint, can move a body's
    segment (``start``, ``end`` (3,) in joint ``joint``'s frame) in inertial space, beyond the
    joint's own motion of it in the base frame (module docstring), shape (n,)."""
    com_rate, spin_rate, com_extent = base_rates(robot)
    _, extent = point_levers(robot, joint, np.stack([start, end]))
    return np.asarray(com_rate + spin_rate * (extent + com_extent))


def to_base_frame(points: FloatArray, rotation: FloatArray, position: FloatArray) -> FloatArray:
    """Inertial points (..., m, 3) in the base frame of poses ``rotation`` (B, 3, 3) and
    ``position`` (B, 3) (inertial from base): ``R^T (x - p)``, shape (B, m, 3)."""
    return np.asarray(np.einsum("bji,bmj->bmi", rotation, points - position[:, None, :]))
