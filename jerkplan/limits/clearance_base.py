"""The base's pose along P trajectories, for the clearance limit's inertial keep-out zones.

The base's rotation ``R`` is integrated from its zero-momentum angular velocity with the
fourth-order Hermite-Magnus scheme of the attitude limit (`jerkplan.robot.attitude`), on the
problem's sample grid; between samples, one step of the same scheme from the interval's start
sample gives the rotation at any instant (the attitude limit's dense output). The base's
origin follows exactly from the fixed centre of mass (`jerkplan.robot.end_pose`):
``p = c(q_start) - R c(q)`` (in the plane for a planar base).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.attitude import attitude_rotations
from jerkplan.robot.batch import free_floating_dynamics
from jerkplan.robot.clearance import BasePose
from jerkplan.robot.end_pose import arm_poses
from jerkplan.robot.vec3 import exp_so3

IntArray = NDArray[np.int64]


class BasePoses:
    """The base's pose at the grid samples of P trajectories and at instants between them.

    Args:
        problem: the problem (its robot and spline).
        samples: (P, 4, S, Ns, n), ``problem.spline.samples(X)``.
    """

    def __init__(self, problem: Problem, samples: FloatArray) -> None:
        self.problem = problem
        robot = problem.robot
        P, _, S, Ns, n = samples.shape
        self.shape = (P, S, Ns)
        self.start_com = arm_poses(robot, np.asarray(problem.spline.start.q)[None, :]).com[0]
        if robot.base == "fixed":
            self.rotation = np.broadcast_to(np.eye(3), (P, S, Ns, 3, 3)).copy()
            self.spin = np.zeros((P, S, Ns, 2, 3))
        else:
            q, qd, qdd = (samples[:, k].reshape(-1, n) for k in range(3))
            dynamics = free_floating_dynamics(robot, q, qd, qdd)
            w = dynamics.base_twist[:, 3:].reshape(P, S * Ns, 3)
            wd = dynamics.base_accel[:, 3:].reshape(P, S * Ns, 3)
            times = problem.spline.sample_times.ravel()
            self.rotation = attitude_rotations(times, w, wd).reshape(P, S, Ns, 3, 3)
            self.spin = np.stack([w, wd], axis=-2).reshape(P, S, Ns, 2, 3)
        self.position = self._origin(self.rotation.reshape(-1, 3, 3), samples[:, 0].reshape(-1, n))

    def _origin(self, rotation: FloatArray, q: FloatArray) -> FloatArray:
        """The base's origin (B, 3), m, at rotations (B, 3, 3) and configurations q (B, n)."""
        robot = self.problem.robot
        if robot.base == "fixed":
            return np.zeros((q.shape[0], 3))
        com = arm_poses(robot, q).com
        origin = self.start_com - np.einsum("bij,bj->bi", rotation, com)
        if robot.base == "planar":
            origin[:, 2] = 0.0
        return np.asarray(origin)

    def grid(self) -> BasePose:
        """Rotations (P * S * Ns, 3, 3) and origins (P * S * Ns, 3) at every grid sample."""
        return self.rotation.reshape(-1, 3, 3), self.position

    def at(
        self,
        rows: IntArray,
        segment: IntArray,
        t: FloatArray,
        q: FloatArray,
        qd: FloatArray,
        qdd: FloatArray,
    ) -> BasePose:
        """The pose at B instants: trajectory ``rows``, ``segment`` and normalised time ``t``
        (each (B,)), where the joints are at ``q``, ``qd``, ``qdd`` (B, n): one step of the
        grid's scheme from the sample before each instant."""
        robot = self.problem.robot
        if robot.base == "fixed":
            return np.broadcast_to(np.eye(3), (t.size, 3, 3)).copy(), np.zeros((t.size, 3))
        spline = self.problem.spline
        grid = spline.normalised_grid
        sample = np.clip(np.searchsorted(grid, t, side="right") - 1, 0, grid.size - 2)
        start = self.rotation[rows, segment, sample]
        spin = self.spin[rows, segment, sample]  # (B, 2, 3)
        dynamics = free_floating_dynamics(robot, q, qd, qdd)
        w0, wd0 = spin[:, 0], spin[:, 1]
        w1, wd1 = dynamics.base_twist[:, 3:], dynamics.base_accel[:, 3:]
        dt = ((t - grid[sample]) * spline.durations[segment])[:, None]
        h2 = dt * dt / 12.0
        omega = 0.5 * (w0 + w1) * dt + h2 * (wd0 - wd1) + h2 * np.cross(w0, w1)
        rotation = start @ exp_so3(omega)
        return rotation, self._origin(rotation, q)
