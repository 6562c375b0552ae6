"""Every objective a problem can minimise, alone or several at once, for P trajectories.

The jerk objectives are exact (:mod:`jerkplan.trajectory.objectives`). The others read the
free-floating motion on the problem's sample grid (the one the limits use), so they need
the dynamics:

- ``base-attitude``: the largest rotation angle of the base from its start attitude over
  the motion, rad (the quantity of the ``base_attitude`` limit, at the same samples);
- ``base-attitude-final``: that angle at the end of the motion, rad;
- ``base-moment``: the peak norm of the moment the arm applies to the base about its centre
  of mass, N m (the ``base_moment`` limit's quantity);
- ``effort``: the integral over the motion of the sum of the squared joint torques,
  N^2 m^2 s, by composite Simpson quadrature on each segment's samples: error O(h^4),
  within 1e-4 relative at the default 50 samples per segment (measured 3.6e-5 on the
  paper's task), over 10 times smaller per doubling of ``sampling.per_segment``
  (tests/planning_objectives_test.py).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson

from jerkplan.ga.moea import FrontEvaluation
from jerkplan.limits import FEASIBILITY_TOLERANCE, LimitSet
from jerkplan.limits.motion import MotionSampler, SampledMotion
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.problem.schema import DYNAMIC_OBJECTIVES, JERK_OBJECTIVES
from jerkplan.trajectory.objectives import OBJECTIVE_UNITS, objective_values

UNITS: dict[str, str] = {
    **OBJECTIVE_UNITS,
    "base-attitude": "rad",
    "base-attitude-final": "rad",
    "base-moment": "N m",
    "effort": "N^2 m^2 s",
}
"""SI unit of every objective kind."""


def _attitude(motion: SampledMotion) -> FloatArray:
    assert motion.base_attitude is not None
    return motion.base_attitude.reshape(motion.population, -1)


def _peak_attitude(problem: Problem, motion: SampledMotion) -> FloatArray:
    return np.asarray(_attitude(motion).max(axis=1))


def _final_attitude(problem: Problem, motion: SampledMotion) -> FloatArray:
    return np.asarray(_attitude(motion)[:, -1])


def _peak_moment(problem: Problem, motion: SampledMotion) -> FloatArray:
    assert motion.base_moment is not None
    return np.asarray(motion.base_moment.reshape(motion.population, -1).max(axis=1))


def _effort(problem: Problem, motion: SampledMotion) -> FloatArray:
    assert motion.tau is not None
    squared = np.sum(motion.tau**2, axis=-1)  # (P, S, Ns)
    times = problem.spline.sample_times  # (S, Ns)
    per_segment = simpson(squared, x=times[None, :, :], axis=-1)  # (P, S)
    return np.asarray(per_segment.sum(axis=1))


DynamicObjective = Callable[[Problem, SampledMotion], FloatArray]

DYNAMIC: dict[str, DynamicObjective] = {
    "base-attitude": _peak_attitude,
    "base-attitude-final": _final_attitude,
    "base-moment": _peak_moment,
    "effort": _effort,
}

_ATTITUDE = frozenset({"base-attitude", "base-attitude-final"})


@dataclass(frozen=True)
class ObjectiveSet:
    """The objectives of one problem, in order: ``kinds`` (M,)."""

    problem: Problem
    kinds: tuple[str, ...]

    def __post_init__(self) -> None:
        unknown = [k for k in self.kinds if k not in JERK_OBJECTIVES and k not in DYNAMIC]
        if unknown:
            raise ValueError(f"unknown objective kinds {unknown}")

    @property
    def needs_dynamics(self) -> bool:
        return any(k in DYNAMIC for k in self.kinds)

    @property
    def needs_attitude(self) -> bool:
        return any(k in _ATTITUDE for k in self.kinds)

    @property
    def units(self) -> tuple[str, ...]:
        return tuple(UNITS[k] for k in self.kinds)

    def values(self, motion: SampledMotion) -> FloatArray:
        """Every objective of the P motions, shape (P, M), each in its unit."""
        columns = [
            objective_values(self.problem.spline, motion.x, kind)
            if kind in JERK_OBJECTIVES
            else DYNAMIC[kind](self.problem, motion)
            for kind in self.kinds
        ]
        return np.stack(columns, axis=1)


class ObjectivesFitness:
    """Fitness of a multi-objective run: X (P, D) -> objectives (P, M) and violations (P, K).

    One motion sampler serves the objectives and the limits, with dynamics (and attitude)
    when either needs them. Counts the individuals it evaluates.
    """

    def __init__(self, problem: Problem, kinds: tuple[str, ...]) -> None:
        self.problem = problem
        self.objectives = ObjectiveSet(problem, kinds)
        self.limits = LimitSet(problem)
        limit_kinds = {limit.kind for limit in self.limits.dynamic}
        self.sampler = MotionSampler(
            problem,
            dynamics=self.limits.needs_dynamics or self.objectives.needs_dynamics,
            attitude="base_attitude" in limit_kinds or self.objectives.needs_attitude,
        )
        self.evaluations = 0

    def motion(self, X: FloatArray) -> SampledMotion:
        """The sampled motion of ``X`` (P, D) with everything objectives and limits read."""
        return self.sampler(X)

    def __call__(self, X: FloatArray) -> FrontEvaluation:
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        self.evaluations += X.shape[0]
        motion = self.sampler(X)
        violation = self.limits.violations(motion)
        violation[violation <= FEASIBILITY_TOLERANCE] = 0.0
        return FrontEvaluation(objectives=self.objectives.values(motion), violation=violation)


assert set(DYNAMIC) == set(DYNAMIC_OBJECTIVES), "the schema and the objectives disagree"
