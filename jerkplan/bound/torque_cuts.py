"""Valid linear cuts of the torque limits over a box of knots.

At every grid sample the torque model over the box (`TorqueEnclosure`) says
``tau(x) = value + grad . (x - x0) + r`` with ``|r| <= rem``. A trajectory that meets
``lower <= tau <= upper`` at that sample therefore meets the two linear rows

    grad . x <= upper + rem - value + grad . x0,
    -grad . x <= rem - lower + value - grad . x0,

for every ``x`` in the box: adding them to the kinematic programme restricted to the box
removes no feasible trajectory, so its optimum stays a lower bound. A row the whole box
meets is left out (it cuts nothing); a box that breaks a row everywhere gives an infeasible
programme (the box holds no feasible knots).
"""

from __future__ import annotations

import numpy as np

from jerkplan.bound.dynamics_enclosure import TorqueEnclosure
from jerkplan.bound.inertia_series import InertiaSeries
from jerkplan.problem.model import FloatArray, Problem


class TorqueCuts:
    """The torque cuts of one problem at its grid samples.

    Attributes:
        enclosure: the torque models at every grid sample (both ends of every segment).
        lower, upper: shape (n,), the torque limits, N m (+-inf where unset).
    """

    def __init__(self, problem: Problem, series: InertiaSeries | None = None) -> None:
        spline = problem.spline
        S, Ns = spline.n_segments, spline.samples_per_segment
        segments = np.repeat(np.arange(S), Ns).astype(np.int64)
        t = np.tile(spline.normalised_grid, S)
        self.enclosure = TorqueEnclosure(problem.robot, spline, segments, t, series)
        self.lower = np.asarray(problem.limits.tau.lower, dtype=np.float64)
        self.upper = np.asarray(problem.limits.tau.upper, dtype=np.float64)

    def rows(self, lo: FloatArray, hi: FloatArray) -> tuple[FloatArray, FloatArray] | None:
        """The cuts over the box ``[lo, hi]`` (shape (D,) each) as ``A @ x <= b``.

        Returns:
            ``A`` (R, D) and ``b`` (R,), each row scaled to a largest entry of 1, or None
            when the box is too wide for the models (the inertia cannot be inverted over it).
        """
        x0 = 0.5 * (lo + hi)
        rho = 0.5 * (hi - lo)
        try:
            tau = self.enclosure.torque(x0, rho)
        except ValueError:
            return None
        g = tau.grad  # (B, n, D)
        at_x0 = g @ x0  # (B, n)
        upper = np.broadcast_to(self.upper, tau.value.shape)
        lower = np.broadcast_to(self.lower, tau.value.shape)
        up = np.isfinite(upper) & (tau.upper > upper)
        down = np.isfinite(lower) & (tau.lower < lower)
        A = np.concatenate([g[up], -g[down]])
        b = np.concatenate(
            [
                (upper + tau.rem - tau.value + at_x0)[up],
                (tau.rem - lower + tau.value - at_x0)[down],
            ]
        )
        scale = np.abs(A).max(axis=1) if A.shape[0] else np.zeros(0)
        scale = np.where(scale > 0.0, scale, 1.0)
        return A / scale[:, None], b / scale
