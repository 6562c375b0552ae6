"""One limit, one contract: a bounded quantity of the motion and everything derived from it.

A `Limit` is a quantity sampled on the problem's grid, in ``channels`` (one per joint, or
one for a norm), with a lower and an upper bound per channel (``+-inf`` where none). Its
*sides* are the finite bounds: side ``k`` is ``sign_k * value[channel_k] <= rhs_k`` with
``sign_k = +1`` for an upper bound and ``-1`` for a lower one. Every consumer derives what it
needs from those sides, and nothing restates them:

- `excess`: ``sign * value - rhs`` per side over time (its unit; ``<= 0`` is met): exact
  per segment for q, v, a and jerk (`extreme_excess`, `covered_excess`), per sample interval
  with located peaks for the dynamics (`interval_excess`), or at the grid samples
  (`grid_excess`), as the rule that judged the motion chose (`jerkplan.limits.rules`);
- `peak`: the continuous-time maximum of each side's quantity, by the same rule;
- `normalised`: the excess divided by the side's scale (the GA's, the polish's ``g <= 0``);
- `margin` and `violation`: the worst of those over the motion;
- `affine_rows`: for a limit whose quantity is affine in the knots (q, v, a: derivative
  ``order`` of the spline), the same sides applied to the spline's affine map, the rows
  ``A x <= b`` of the kinematic LP.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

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
        order: for a quantity that is the spline's derivative ``order`` (0 = position .. 3 =
            jerk), the order; None for a quantity that is not affine in the knots (dynamics).
        terminal: a quantity of the final instant only (an end-effector goal's errors: one
            value per trajectory, ``source`` of shape (P, 1, channels)), not of every sample:
            nothing between samples to search, its excess is its value.
        own_peaks: its interval peaks come from its own judgement between samples
            (`jerkplan.limits.clearance`), not from the dynamics' peak search.
    """

    kind: str
    quantity: str
    unit: str
    lower: FloatArray
    upper: FloatArray
    scale: FloatArray
    source: ValueSource
    order: int | None = None
    terminal: bool = False
    own_peaks: bool = False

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
        cls,
        kind: str,
        quantity: str,
        unit: str,
        bound: float,
        source: ValueSource,
        terminal: bool = False,
    ) -> Limit:
        """An upper bound on one non-negative quantity, normalised by the bound itself."""
        upper = np.array([bound])
        scale = np.array([bound if np.isfinite(bound) else 1.0])
        return cls(
            kind, quantity, unit, np.array([-np.inf]), upper, scale, source, terminal=terminal
        )

    # -- the sides: the one definition every consumer derives from ---------------------------

    @cached_property
    def _sides(self) -> tuple[NDArray[np.int64], FloatArray, FloatArray, FloatArray]:
        """Per finite bound: channel index, sign, right-hand side and scale, each (K,)."""
        channels = np.arange(self.upper.shape[0], dtype=np.int64)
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

    def grid_excess(self, motion: SampledMotion) -> FloatArray:
        """``sign * value - rhs`` at every grid sample, shape (P, N * K), in `unit`.

        Layout: sample-major, sides within a sample. (P, 0) when the limit is not set or its
        quantity was not sampled.
        """
        population = motion.population
        values = self.source(motion)
        if values is None or not self.is_set:
            return np.zeros((population, 0))
        channel, sign, rhs, _ = self._sides
        return np.asarray((sign * values[..., channel] - rhs).reshape(population, -1))

    def excess(self, motion: SampledMotion) -> FloatArray:
        """``sign * value - rhs`` of P motions over time, in `unit`; <= 0 is met.

        "Over time" is read as the rule that judged the motion chose for this limit
        (`SampledMotion.readers`, `jerkplan.limits.rules`): `extreme_excess`,
        `covered_excess` or `interval_excess`; at the grid samples (`grid_excess`) for a limit
        it chose nothing for. Sides are always the innermost axis. (P, 0) when the limit is
        not set.
        """
        if not self.is_set:
            return np.zeros((motion.population, 0))
        read = motion.readers.get(self.kind)
        return self.grid_excess(motion) if read is None else read(motion)

    def interval_excess(self, motion: SampledMotion) -> FloatArray:
        """The excess over each closed sample interval (`SampledMotion.peaks`): the dynamic
        limits' maxima, located on the exact dynamics where they can come near the bound,
        shape (P, I * K), interval-major; or the GA's screening bound per segment, shape
        (P, S * K) (`jerkplan.limits.peaks`). The grid's without peaks of this kind."""
        found = None if motion.peaks is None else motion.peaks.get(self.kind)
        if found is None:
            return self.grid_excess(motion)
        return np.asarray(found.excess.reshape(motion.population, -1))

    def extreme_excess(self, motion: SampledMotion) -> FloatArray:
        """The exact maximum over each closed segment of an affine limit, shape (P, S * K),
        segment-major, from `SampledMotion.extremes` (never below the segment's samples);
        the grid's without extremes."""
        if self.order is None or motion.extremes is None:
            return self.grid_excess(motion)
        channel, sign, rhs, _ = self._sides
        extremes = motion.extremes
        high = extremes.maximum[:, self.order][..., channel]  # (P, S, K)
        low = extremes.minimum[:, self.order][..., channel]
        exact = np.where(sign > 0, high, -low) - rhs
        # never below the grid's own samples of the same segment (round-off only)
        grid = self.grid_excess(motion).reshape(motion.population, exact.shape[1], -1, rhs.size)
        return np.asarray(np.maximum(exact, grid.max(axis=2)).reshape(motion.population, -1))

    def covered_excess(self, motion: SampledMotion) -> FloatArray:
        """For feasibility: when every segment of an affine limit is below its bound by
        `SampledMotion.sampled_bounds` (rigorous, from the samples), those bounds, shape
        (P, S * K); otherwise `extreme_excess`. The same verdict, no roots solved when the
        limit is met with room."""
        bounds = None if self.order is None else motion.sampled_bounds(self.order)
        if bounds is not None:
            channel, sign, rhs, _ = self._sides
            low, high = bounds
            covered = np.where(sign > 0, high[..., channel], -low[..., channel]) - rhs
            if (covered <= 0.0).all():  # every segment is met: no root needs finding
                return np.asarray(covered.reshape(motion.population, -1))
        return self.extreme_excess(motion)

    def peak(self, motion: SampledMotion) -> FloatArray:
        """Largest ``sign * value`` of each side over the motion, shape (P, K), in `unit`.

        The quantity's peak (its maximum for an upper side, minus its minimum for a lower
        one) over time, by the rule of `excess`: exact for an affine limit, located on the
        exact dynamics for a dynamic one (every side on a `Peaks` motion; on a `Report` one
        the limit's worst side, on a `Certify` one the sides that come near their bound, the
        others from their samples), at the samples for a `Grid` motion. Side order: the
        finite upper bounds by channel, then the finite lower bounds (see `sides`).
        """
        _channel, _, rhs, _ = self._sides
        excess = self.excess(motion)
        if excess.shape[1] == 0:
            return np.zeros((motion.population, 0))
        return np.asarray(excess.reshape(motion.population, -1, rhs.size).max(axis=1) + rhs)

    @property
    def sides(self) -> tuple[NDArray[np.int64], FloatArray, FloatArray]:
        """Per finite bound: channel index, sign (+1 upper, -1 lower) and right-hand side (K,)."""
        channel, sign, rhs, _ = self._sides
        return channel, sign, rhs

    def normalised(self, motion: SampledMotion) -> FloatArray:
        """`excess` divided by each side's scale, shape (P, N * K): the constraint ``g <= 0``."""
        excess = self.excess(motion)
        if excess.shape[1] == 0:
            return excess
        scale = self._sides[3]
        return np.asarray(excess / np.tile(scale, excess.shape[1] // scale.size))

    def margin(self, motion: SampledMotion) -> FloatArray:
        """Worst margin over the motion, shape (P,), in `unit`; negative = violated, inf unset."""
        excess = self.excess(motion)
        if excess.shape[1] == 0:
            return np.full(motion.population, np.inf)
        return np.asarray(-excess.max(axis=1))

    def violation(self, motion: SampledMotion) -> FloatArray:
        """Worst normalised violation over the motion, shape (P,), >= 0 (0 = met)."""
        g = self.normalised(motion)
        if g.shape[1] == 0:
            return np.zeros(motion.population)
        return np.asarray(np.maximum(g.max(axis=1), 0.0))

    def affine_rows(self, spline: KnotSpline) -> tuple[FloatArray, FloatArray]:
        """The sides as rows ``A x <= b`` on the spline's grid, shapes (N * K, D), (N * K,).

        Rows are in `unit`, sample-major as in `grid_excess`, so ``x @ A.T - b`` equals
        ``grid_excess`` of the motion of ``x``. Only for an `affine` limit.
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

    def point_rows(
        self,
        spline: KnotSpline,
        segments: NDArray[np.int64],
        t: FloatArray,
        sides: NDArray[np.int64],
    ) -> tuple[FloatArray, FloatArray]:
        """Rows ``A x <= b`` of chosen sides at arbitrary points: cutting planes for the LP.

        Args:
            spline: the problem's spline.
            segments, t: shape (B,), segment and normalised time of each point.
            sides: shape (B,), index of the side (into `sides`) each row enforces.

        Returns:
            A of shape (B, D) and b of shape (B,), in `unit`: the side's bound at that instant,
            which every feasible trajectory meets (so each row is valid for every ``x``).
        """
        if self.order is None:
            raise ValueError(f"the {self.quantity} limit is not affine in the knots")
        channel, sign, rhs, _ = self._sides
        matrix, offset = spline.point_map(segments, t, self.order)  # (B, n, D), (B, n)
        rows = np.arange(segments.size)
        A = matrix[rows, channel[sides]] * sign[sides, None]
        b = rhs[sides] - sign[sides] * offset[rows, channel[sides]]
        return np.asarray(A), np.asarray(b)
