"""A problem after validation and resolution against its robot: numbers only, trusted."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga.settings import GASettings
from jerkplan.problem.free_durations import FreeDurations
from jerkplan.robot.clearance import ClearanceGeometry
from jerkplan.robot.end_pose import PoseTarget
from jerkplan.robot.model import Robot
from jerkplan.trajectory.objectives import ObjectiveKind
from jerkplan.trajectory.spline import KnotSpline

FloatArray = NDArray[np.float64]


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
    """Every limit of a problem, in SI units; ``inf`` (``-inf`` for a lower bound) where a
    limit is not set, the one marker of "no limit" in memory (the problem file writes
    ``none`` or leaves the key out, result.json writes ``null``).

    Attributes:
        q, v, a, tau, jerk: joint position (rad), velocity (rad/s), acceleration (rad/s^2),
            torque (N m) and jerk (rad/s^3) bounds.
        base_force: N, norm of the force the arm applies to the base.
        base_moment: N m, norm of its moment about the base's centre of mass.
        base_attitude: rad, angle of the base rotation from its start.
        end_effector_position, end_effector_orientation: m and rad, the tolerances of an
            end-effector goal (`Problem.goal_pose`): distance and rotation angle from the
            target at the final instant.
        via_position, via_orientation: m and rad, per Cartesian via (`Problem.via_poses`),
            its tolerances (orientation inf for a via without one); empty without vias.
        clearance: m, the required clearance to the spacecraft, between the arm's links and
            to the keep-out zones (inf: a category not checked), or None (no clearance limit).
    """

    q: JointBounds
    v: JointBounds
    a: JointBounds
    tau: JointBounds
    jerk: JointBounds
    base_force: float = float("inf")
    base_moment: float = float("inf")
    base_attitude: float = float("inf")
    end_effector_position: float = float("inf")
    end_effector_orientation: float = float("inf")
    via_position: tuple[float, ...] = ()
    via_orientation: tuple[float, ...] = ()
    clearance: tuple[float, float, float] | None = None

    @property
    def needs_dynamics(self) -> bool:
        """Whether any limit depends on torques or the base's motion."""
        return bool(
            self.tau.is_set
            or np.isfinite(self.base_force)
            or np.isfinite(self.base_moment)
            or np.isfinite(self.base_attitude)
            or np.isfinite(self.end_effector_position)
            or np.isfinite(self.end_effector_orientation)
            or bool(self.via_position)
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
        objectives: every objective of a multi-objective problem (or of a list of one, or
            the one that is not a jerk kind), in the file's order; empty when ``objective``
            alone is minimised (`minimised` names the one a one-objective solve minimises).
        goal_pose: the end-effector target of an end-effector goal, or None (a joint goal).
            With one, the spline has a free goal (`KnotSpline.free_goal`): the final joint
            positions are the last n decision entries, searched in ``search_q``'s box.
        goal_start: for an end-effector goal, the initial guess's pose error (m, rad) at the
            final instant along the straight joint path to ``spline.goal.q``
            (`jerkplan.robot.inverse`), else None.
        knot_q: shape (m, n), rad, the inter-knot positions that joint vias fix (NaN where
            free; the search box holds them there), or None without joint vias.
        via_poses: per Cartesian via, its inter-knot (1..m) and end-effector target.
        free_durations: ``task.durations`` written as a mapping (free total or split), the
            outer search's range; None for fixed durations. ``spline`` then holds the
            largest total, split as given (evenly for a free split).
        clearance: the bodies and pairs of the clearance limit, or None without one.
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
    goal_pose: PoseTarget | None = None
    goal_start: tuple[float, float] | None = None
    knot_q: FloatArray | None = None
    via_poses: tuple[tuple[int, PoseTarget], ...] = ()
    free_durations: FreeDurations | None = None
    clearance: ClearanceGeometry | None = None

    @property
    def has_front(self) -> bool:
        """Whether solving this problem gives a Pareto front: it lists several objectives."""
        return len(self.objectives) > 1

    @property
    def minimised(self) -> str:
        """The objective a one-objective solve minimises and result.json's ``objective.kind``:
        the one objective the file names (any kind), else ``objective`` (a front's jerk one)."""
        return self.objectives[0] if len(self.objectives) == 1 else self.objective

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.robot.joint_names

    @property
    def search_lower(self) -> FloatArray:
        """Lower corner of the search box, shape (D,), decision-vector layout."""
        m = self.spline.n_knots
        goal = [self.search_q.lower] if self.spline.free_goal else []
        q = self._fixed(np.tile(self.search_q.lower, m))
        return np.concatenate([q, np.tile(self.search_v.lower, m), *goal])

    @property
    def search_upper(self) -> FloatArray:
        """Upper corner of the search box, shape (D,), decision-vector layout."""
        m = self.spline.n_knots
        goal = [self.search_q.upper] if self.spline.free_goal else []
        q = self._fixed(np.tile(self.search_q.upper, m))
        return np.concatenate([q, np.tile(self.search_v.upper, m), *goal])

    def _fixed(self, q: FloatArray) -> FloatArray:
        """Inter-knot positions ``q`` (m n,) with the joint vias' values where they fix one."""
        if self.knot_q is None:
            return q
        fixed = self.knot_q.ravel()
        return np.where(np.isnan(fixed), q, fixed)
