"""One limit, one contract: a bounded quantity of the motion and everything derived from it.

A `Limit` is a quantity sampled on the problem's grid, in ``channels`` (one per joint, or
one for a norm), with a lower and an upper bound per channel (``+-inf`` where none). Its
*sides* are the finite bounds: side ``k`` is ``sign_k * value[channel_k] <= rhs_k`` with
``sign_k = +1`` for an upper bound and ``-1`` for a lower one. Every consumer derives what it
needs from those sides, and nothing restates them:

- `excess`: ``sign * value - rhs`` per sample and side (its unit; ``<= 0`` is met);
- `normalised`: the excess divided by the side's scale (the GA's, the polish's ``g <= 0``);
- `margin` and `violation`: the worst of those over the grid;
- `affine_rows`: for a limit whose quantity is affine in the knots (q, v, a: derivative
  ``order`` of the spline), the same sides applied to the spline's affine map, the rows
  ``A x <= b`` of the kinematic LP.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from jerkplan.limits.motion import SampledMotion
from jerkplan.problem.model import FloatArray, JointBounds
from jerkplan.trajectory.spline import KnotSpline

ValueSource = Callable[[SampledMotion], FloatArray | None]
"""Reads a limit's quantity from a motion: shape (P, N, channels), or None when not sampled."""


def joint_scale(bounds: JointBounds) -> FloatArray:
    """Per-joint normalisation: half the interval, or the finite side's magnitude, or 1."""
    half = (bounds.upper - bounds.lower) / 2.0
    side = np.where(np.isfinite(bounds.upper), np.abs(bounds.upper), np.abs(bounds.lower))
    scale = np.where(np.isfinite(half), half, np.where(np.isfinite(side), side, 1.0))
    return np.asarray(np.maximum(scale, 1e-12))


@dataclass(frozen=True, eq=False)
class Limit:
    """One limit kind of one problem.

    Attributes:
        kind: its key in a problem file and a result (``q``, ``tau``, ``base_force``, ...).
        quantity: a person's name for it (``velocity``, ``base moment``).
        unit: SI unit of the quantity, its bounds and its margin.
        lower, upper: shape (channels,), bounds per channel, ``+-inf`` where none.
        scale: shape (channels,), the normalisation of a violation (positive).
        source: reads the sampled quantity from a `SampledMotion`.
        order: for a quantity that is the spline's derivative ``order`` (0 = position), the
            order; None for a quantity that is not affine in the knots (dynamics).
    """

    kind: str
    quantity: str
    unit: str
    lower: FloatArray
    upper: FloatArray
    scale: FloatArray
    source: ValueSource
    order: int | None = None

    @classmethod
    def of_joints(
        cls,
        kind: str,
        quantity: str,
        unit: str,
        bounds: JointBounds,
        source: ValueSource,
        order: int | None = None,
    ) -> Limit:
        """A per-joint limit normalised by `joint_scale`."""
        return cls(
            kind, quantity, unit, bounds.lower, bounds.upper, joint_scale(bounds), source, order
        )

    @classmethod
    def of_norm(
        cls, kind: str, quantity: str, unit: str, bound: float, source: ValueSource
    ) -> Limit:
        """An upper bound on one non-negative quantity, normalised by the bound itself."""
        upper = np.array([bound])
        scale = np.array([bound if np.isfinite(bound) else 1.0])
        return cls(kind, quantity, unit, np.array([-np.inf]), upper, scale, source)

    # -- the sides: the one definition every consumer derives from ---------------------------

    @cached_property
    def _sides(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Per finite bound: channel index, sign, right-hand side and scale, each (K,)."""
        channels = np.arange(self.upper.shape[0])
        up, lo = np.isfinite(self.upper), np.isfinite(self.lower)
        channel = np.concatenate([channels[up], channels[lo]])
        sign = np.concatenate([np.ones(int(up.sum())), -np.ones(int(lo.sum()))])
        rhs = np.concatenate([self.upper[up], -self.lower[lo]])
        return channel, sign, rhs, self.scale[channel]

    @property
    def is_set(self) -> bool:
        """Whether any bound is finite."""
        return self._sides[0].size > 0

    @property
    def affine(self) -> bool:
        """Whether the quantity is affine in the knots, so that the LP can hold it exactly."""
        return self.order is not None

    @property
    def needs_dynamics(self) -> bool:
        return self.is_set and not self.affine

    def excess(self, motion: SampledMotion) -> FloatArray:
        """``sign * value - rhs`` of P motions, shape (P, N * K), in `unit`; <= 0 is met.

        Layout: sample-major, sides within a sample. (P, 0) when the limit is not set or its
        quantity was not sampled.
        """
        population = motion.population
        values = self.source(motion)
        if values is None or not self.is_set:
            return np.zeros((population, 0))
        channel, sign, rhs, _ = self._sides
        return np.asarray((sign * values[..., channel] - rhs).reshape(population, -1))

    def normalised(self, motion: SampledMotion) -> FloatArray:
        """`excess` divided by each side's scale, shape (P, N * K): the constraint ``g <= 0``."""
        excess = self.excess(motion)
        if excess.shape[1] == 0:
            return excess
        scale = self._sides[3]
        return np.asarray(excess / np.tile(scale, excess.shape[1] // scale.size))

    def margin(self, motion: SampledMotion) -> FloatArray:
        """Worst margin over the grid, shape (P,), in `unit`: negative = violated; inf if unset."""
        excess = self.excess(motion)
        if excess.shape[1] == 0:
            return np.full(motion.population, np.inf)
        return np.asarray(-excess.max(axis=1))

    def violation(self, motion: SampledMotion) -> FloatArray:
        """Worst normalised violation over the grid, shape (P,), >= 0 (0 = met)."""
        g = self.normalised(motion)
        if g.shape[1] == 0:
            return np.zeros(motion.population)
        return np.asarray(np.maximum(g.max(axis=1), 0.0))

    def affine_rows(self, spline: KnotSpline) -> tuple[FloatArray, FloatArray]:
        """The sides as rows ``A x <= b`` on the spline's grid, shapes (N * K, D), (N * K,).

        Rows are in `unit`, sample-major as in `excess`, so ``x @ A.T - b`` equals ``excess``
        of the motion of ``x``. Only for an `affine` limit.
        """
        if self.order is None:
            raise ValueError(f"the {self.quantity} limit is not affine in the knots")
        matrix, offset = spline.sample_map()
        D, n = spline.dimension, spline.n_joints
        A_order = matrix.reshape(D, 4, -1, n)[:, self.order]  # (D, N, n)
        c_order = offset.reshape(4, -1, n)[self.order]  # (N, n)
        channel, sign, rhs, _ = self._sides
        A = np.moveaxis(A_order[:, :, channel] * sign, 0, -1).reshape(-1, D)
        b = (rhs - sign * c_order[:, channel]).reshape(-1)
        return np.asarray(A), np.asarray(b)
