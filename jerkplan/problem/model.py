"""A problem after validation and resolution against its robot: numbers only, trusted."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga.settings import GASettings
from jerkplan.problem.memo import Memo
from jerkplan.robot.model import Robot
from jerkplan.trajectory.objectives import ObjectiveKind
from jerkplan.trajectory.spline import KnotSpline

FloatArray = NDArray[np.float64]

JUDGEMENTS_KEPT = 4
"""Motions of this many single trajectories, judged from a cold start, a `Problem` keeps for
every `LimitSet` of it (`Problem.judgements`)."""


@dataclass(frozen=True)
class JointBounds:
    """Per-joint lower and upper bounds, each of shape (n,); +-inf where there is none."""

    lower: FloatArray
    upper: FloatArray

    @property
    def is_set(self) -> bool:
        """Whether any bound is finite."""
        return bool(np.isfinite(self.lower).any() or np.isfinite(self.upper).any())


@dataclass(frozen=True)
class Limits:
    """Every limit of a problem, in SI units; ``inf`` where a limit is not set.

    Attributes:
        q, v, a, tau: joint position (rad), velocity (rad/s), acceleration (rad/s^2) and
            torque (N m) bounds.
        base_force: N, norm of the force the arm applies to the base.
        base_moment: N m, norm of its moment about the base's centre of mass.
        base_attitude: rad, angle of the base rotation from its start.
        jerk: joint jerk bounds (rad/s^3), or None when the problem file sets none.
    """

    q: JointBounds
    v: JointBounds
    a: JointBounds
    tau: JointBounds
    base_force: float = float("inf")
    base_moment: float = float("inf")
    base_attitude: float = float("inf")
    jerk: JointBounds | None = None

    @property
    def needs_dynamics(self) -> bool:
        """Whether any limit depends on torques or the base's motion."""
        return bool(
            self.tau.is_set
            or np.isfinite(self.base_force)
            or np.isfinite(self.base_moment)
            or np.isfinite(self.base_attitude)
        )


@dataclass(frozen=True)
class Problem:
    """One planning problem, resolved.

    Attributes:
        path: the problem file.
        robot: the loaded robot.
        spline: start, goal, durations and sample grid.
        limits: every limit, SI units.
        objective: the jerk objective minimised (the first jerk kind of a multi-objective
            problem, or segment-peak-sum when it lists none): the one the LP bounds, the
            polish minimises and the report states.
        search_q, search_v: per-joint box of knot positions and velocities the GA explores
            (the same at every knot); `search_lower` / `search_upper` give it per decision
            vector entry, shape (D,).
        ga: the GA settings as written (presets are resolved by the GA).
        config: the problem with every default filled in, JSON-ready.
        overrides: the ``--set`` overrides applied to the file's data, canonical PATH ->
            parsed VALUE, in the order given (empty when none).
        objectives: every objective of a multi-objective problem (or one that is not a jerk
            kind), in the file's order; empty when ``objective`` alone is minimised.
        judgements: the last `JUDGEMENTS_KEPT` motions its `LimitSet`s judged from a cold
            start, and their grid motions, shared by all of them
            (`jerkplan.limits.limit_set`): a run judges its answer several times (the
            certificate, the polish's start, the infeasibility list, the report) and every
            one after the first by the same rule reads it, by another rule its samples.
            Not a field of the problem: not compared, not copied by `dataclasses.replace`
            (the new problem starts empty), pickled empty.
    """

    path: Path
    robot: Robot
    spline: KnotSpline
    limits: Limits
    objective: ObjectiveKind
    search_q: JointBounds
    search_v: JointBounds
    ga: GASettings
    config: dict[str, Any] = field(default_factory=dict)
    overrides: dict[str, Any] = field(default_factory=dict)
    objectives: tuple[str, ...] = ()
    judgements: Memo = field(
        default_factory=lambda: Memo(2 * JUDGEMENTS_KEPT),
        init=False,
        repr=False,
        compare=False,
    )

    @property
    def has_front(self) -> bool:
        """Whether solving this problem gives a Pareto front (not one jerk objective)."""
        return bool(self.objectives)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.robot.joint_names

    @property
    def search_lower(self) -> FloatArray:
        """Lower corner of the search box, shape (D,), decision-vector layout."""
        m = self.spline.n_knots
        return np.concatenate([np.tile(self.search_q.lower, m), np.tile(self.search_v.lower, m)])

    @property
    def search_upper(self) -> FloatArray:
        """Upper corner of the search box, shape (D,), decision-vector layout."""
        m = self.spline.n_knots
        return np.concatenate([np.tile(self.search_q.upper, m), np.tile(self.search_v.upper, m)])
