"""Every limit of one problem, and the measures the GA, the report, the LP and the polish share.

The limits are checked at the sample times of the problem's grid (both ends of every segment
included); the GA, the lower bound, the polish and the CSV all use that same grid, so a
feasible result meets every limit at every CSV row.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np
from numpy.typing import NDArray

from jerkplan.limits.contract import Limit
from jerkplan.limits.motion import (
    MotionSampler,
    SampledMotion,
    base_attitude,
    base_force,
    base_moment,
    joint_torque,
)
from jerkplan.problem.model import FloatArray, Limits, Problem

LIMIT_KINDS: tuple[str, ...] = (
    "q",
    "v",
    "a",
    "tau",
    "base_force",
    "base_moment",
    "base_attitude",
)
"""Order of the limit kinds in every (P, K) margin or violation array."""

FEASIBILITY_TOLERANCE = 1e-9
"""Largest normalised violation counted as met: round-off on a limit the optimum touches."""


def _kinematic(order: int, motion: SampledMotion) -> FloatArray:
    return motion.kinematic(order)


def problem_limits(limits: Limits) -> tuple[Limit, ...]:
    """One `Limit` per kind of `LIMIT_KINDS`, in that order, set or not."""
    return (
        Limit.of_joints("q", "position", "rad", limits.q, partial(_kinematic, 0), order=0),
        Limit.of_joints("v", "velocity", "rad/s", limits.v, partial(_kinematic, 1), order=1),
        Limit.of_joints("a", "acceleration", "rad/s^2", limits.a, partial(_kinematic, 2), order=2),
        Limit.of_joints("tau", "torque", "N m", limits.tau, joint_torque),
        Limit.of_norm("base_force", "base force", "N", limits.base_force, base_force),
        Limit.of_norm("base_moment", "base moment", "N m", limits.base_moment, base_moment),
        Limit.of_norm("base_attitude", "base attitude", "rad", limits.base_attitude, base_attitude),
    )


@dataclass(frozen=True)
class Linearisation:
    """Normalised constraints ``g(x) <= 0`` of some limits around one ``x``, by central differences.

    Attributes:
        values: g(x), shape (C,).
        jacobian: dg/dx, shape (C, D).
        curvature: |d2g/dx_d^2| per direction, shape (C, D), for second-order back-offs.
    """

    values: FloatArray
    jacobian: FloatArray
    curvature: FloatArray


class LimitSet:
    """The limits of one problem, with the motion sampler they need.

    Attributes:
        problem: the problem.
        limits: one `Limit` per kind of `LIMIT_KINDS`, in that order.
        active: the limits that are set.
        dynamic: the set limits whose quantity is not affine in the knots.
        affine: the set limits whose quantity is affine in the knots (the LP's rows).
    """

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.limits = problem_limits(problem.limits)
        self.active = tuple(limit for limit in self.limits if limit.is_set)
        self.dynamic = tuple(limit for limit in self.active if not limit.affine)
        self.affine = tuple(limit for limit in self.active if limit.affine)
        kinds = {limit.kind for limit in self.dynamic}
        self.motion = MotionSampler(
            problem, dynamics=bool(self.dynamic), attitude="base_attitude" in kinds
        )

    @property
    def needs_dynamics(self) -> bool:
        """Whether a set limit depends on torques or the base's motion."""
        return bool(self.dynamic)

    def margins(self, motion: SampledMotion) -> FloatArray:
        """Worst margin of each kind in its own unit, shape (P, K); inf when unset."""
        return np.stack([limit.margin(motion) for limit in self.limits], axis=1)

    def violations(self, motion: SampledMotion) -> FloatArray:
        """Normalised violation of each kind, shape (P, K), >= 0 (0 = met)."""
        return np.stack([limit.violation(motion) for limit in self.limits], axis=1)

    def feasible(self, motion: SampledMotion) -> NDArray[np.bool_]:
        """Whether each motion meets every limit within `FEASIBILITY_TOLERANCE`, shape (P,)."""
        return np.asarray(self.violations(motion).max(axis=1) <= FEASIBILITY_TOLERANCE)

    def constraints(
        self, motion: SampledMotion, limits: tuple[Limit, ...] | None = None
    ) -> FloatArray:
        """Normalised constraints ``g <= 0`` of ``limits`` (default: the dynamic ones), (P, C).

        Columns: each limit's `Limit.normalised`, concatenated in the order given.
        """
        chosen = self.dynamic if limits is None else limits
        parts = [limit.normalised(motion) for limit in chosen]
        if not parts:
            return np.zeros((motion.population, 0))
        return np.concatenate(parts, axis=1)

    def linearise(
        self, x: FloatArray, step: float, limits: tuple[Limit, ...] | None = None
    ) -> Linearisation:
        """Central-difference linearisation of `constraints` at ``x`` (shape (D,)).

        The ``2 D + 1`` points ``x``, ``x +- step e_d`` go through ONE vectorised motion call.
        """
        D = x.size
        perturb = np.concatenate([np.zeros((1, D)), step * np.eye(D), -step * np.eye(D)])
        g = self.constraints(self.motion(x + perturb), limits)  # (2D+1, C)
        plus, minus = g[1 : D + 1], g[D + 1 :]
        return Linearisation(
            values=g[0],
            jacobian=((plus - minus) / (2.0 * step)).T,
            curvature=np.abs(plus + minus - 2.0 * g[0]).T / step**2,
        )

    def affine_rows(self, kinds: tuple[str, ...] | None = None) -> tuple[FloatArray, FloatArray]:
        """Rows ``A x <= b`` of the affine limits (those of ``kinds`` only, if given).

        Shapes (R, D) and (R,), in each limit's unit, in `LIMIT_KINDS` order.
        """
        chosen = [lim for lim in self.affine if kinds is None or lim.kind in kinds]
        spline = self.problem.spline
        rows = [limit.affine_rows(spline) for limit in chosen]
        if not rows:
            return np.zeros((0, spline.dimension)), np.zeros(0)
        return np.concatenate([A for A, _ in rows]), np.concatenate([b for _, b in rows])
