"""Valid linear cuts of the torque limits over a box of knots.

At every grid sample the torque model (`TorqueEnclosure`) over a box of the sample's joint
angles, rates and accelerations ``u = P x + o`` (shape (3n,)) says
``tau = value + g . (u - u0) + r`` with ``|r| <= rem``. A trajectory that meets
``lower <= tau <= upper`` at that sample therefore meets the two linear rows

    (g P) . x <= upper + rem - value + g . (u0 - o),
    -(g P) . x <= rem - lower + value - g . (u0 - o),

for every ``x`` whose ``u`` lies in the box: the box of knots projected, or narrower ranges
proven over the node's relaxation (`jerkplan.bound.tighten`). Adding them to the kinematic
programme restricted to the box removes no feasible trajectory, so its optimum stays a
lower bound. A row the whole box meets is left out (it cuts nothing); a box that breaks a
row everywhere gives an infeasible programme (the box holds no feasible knots).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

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

    def projection(
        self, lo: FloatArray, hi: FloatArray, points: NDArray[np.int64] | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """The ranges of the points' ``(q, v, a)`` over the box ``[lo, hi]``: (B', 3n) each
        (every point, or those of ``points``)."""
        P, o = self.enclosure.local_map
        if points is not None:
            P, o = P[points], o[points]
        centre = P @ (0.5 * (lo + hi)) + o
        radius = np.abs(P) @ (0.5 * (hi - lo))
        return centre - radius, centre + radius

    def rows(
        self,
        lo: FloatArray,
        hi: FloatArray,
        local: tuple[FloatArray, FloatArray] | None = None,
        points: NDArray[np.int64] | None = None,
    ) -> CutRows | None:
        """The cuts over the knots of the box ``[lo, hi]`` (shape (D,) each) whose points'
        ``(q, v, a)`` lie in ``local`` (two arrays (B, 3n), or None: anywhere), at the
        points ``points`` (indices, or None: every point), as ``A @ x <= b``.

        Returns:
            the rows, or None when a box is too wide for the models (the inertia cannot be
            inverted over it).
        """
        every = np.arange(self.enclosure.oq.shape[0], dtype=np.int64)
        points = every if points is None else points
        least, greatest = self.projection(lo, hi, points)
        if local is not None:
            least = np.maximum(least, local[0][points])
            greatest = np.maximum(np.minimum(greatest, local[1][points]), least)
        u0, rho = 0.5 * (least + greatest), 0.5 * (greatest - least)
        try:
            tau = self.enclosure.local_torque(u0, rho)
        except ValueError:
            return None
        P, o = self.enclosure.local_map
        P, o = P[points], o[points]
        g = np.einsum("bjk,bkd->bjd", tau.grad, P)  # (B', n, D)
        shift = np.einsum("bjk,bk->bj", tau.grad, u0 - o)  # g_u . (u0 - o)
        upper = np.broadcast_to(self.upper, tau.value.shape)
        lower = np.broadcast_to(self.lower, tau.value.shape)
        up = np.isfinite(upper) & (tau.upper > upper)
        down = np.isfinite(lower) & (tau.lower < lower)
        A = np.concatenate([g[up], -g[down]])
        b = np.concatenate(
            [
                (upper + tau.rem - tau.value + shift)[up],
                (tau.rem - lower + tau.value - shift)[down],
            ]
        )
        point = points[np.concatenate([np.nonzero(up)[0], np.nonzero(down)[0]])]
        scale = np.abs(A).max(axis=1) if A.shape[0] else np.zeros(0)
        scale = np.where(scale > 0.0, scale, 1.0)
        live = points[(up | down).any(axis=1)]
        return CutRows(
            A / scale[:, None],
            b / scale,
            point.astype(np.int64),
            live,
            points,
            g,
            tau.value - shift,
        )


@dataclass(frozen=True)
class CutRows:
    """The torque cuts of one box.

    Attributes:
        A, b: the rows ``A @ x <= b``, shapes (R, D), (R,), each scaled to a largest entry
            of 1.
        point: shape (R,), the point (grid sample) of each row.
        live: the points whose torque may break a limit somewhere in the box, sorted: the
            only ones any box inside it needs.
        points: the points modelled, (L,).
        slope, offset: the models' affine parts in the knots, ``slope @ x + offset``, shapes
            (L, n, D) and (L, n), N m: an estimate of the torque (for choosing, not proving).
    """

    A: FloatArray
    b: FloatArray
    point: NDArray[np.int64]
    live: NDArray[np.int64]
    points: NDArray[np.int64]
    slope: FloatArray
    offset: FloatArray
