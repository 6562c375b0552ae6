"""Every objective a problem can minimise, alone or several at once, for P trajectories.

The jerk objectives are exact (:mod:`jerkplan.trajectory.objectives`). The others read the
free-floating motion, so they need the dynamics:

- ``base-attitude``: the largest rotation angle of the base from its start attitude over
  the motion, rad: the ``base_attitude`` limit's peak (`jerkplan.limits.Limit.peak`);
- ``base-attitude-final``: that angle at the end of the motion, rad;
- ``base-moment``: the peak norm of the moment the arm applies to the base about its centre
  of mass, N m: the ``base_moment`` limit's peak;
- ``effort``: the integral over the motion of the sum of the squared joint torques,
  N^2 m^2 s, by composite Simpson quadrature on each segment's samples: error O(h^4),
  within 1e-4 relative at the default 50 samples per segment (measured 3.6e-5 on the
  paper's task), over 10 times smaller per doubling of ``sampling.per_segment``
  (tests/planning/test_objectives.py).

Peaks are taken between the samples as the limits are, by the fitness's rule
(`jerkplan.limits.rules`): `Screen` in the GA (per segment the largest sample plus the
curvature term, never below the true peak, as the GA's limits), `Peaks` for the front that
is reported (the located maximum), `Grid` at the samples only. A peak objective whose
quantity has no limit in the problem gets a nominal one (bound 1, never counted as a
violation) so that the limits' machinery finds its peak.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from scipy.integrate import simpson

from jerkplan.ga.types import Evaluation
from jerkplan.limits import FEASIBILITY_TOLERANCE, LIMIT_KINDS, LimitSet, Rule, Screen
from jerkplan.limits.motion import SampledMotion
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.problem.schema import DYNAMIC_OBJECTIVES
from jerkplan.trajectory.objectives import JERK_OBJECTIVES, OBJECTIVE_UNITS, objective_values

UNITS: dict[str, str] = {
    **OBJECTIVE_UNITS,
    "base-attitude": "rad",
    "base-attitude-final": "rad",
    "base-moment": "N m",
    "effort": "N^2 m^2 s",
    "time": "s",
}
"""SI unit of every objective kind."""


def _attitude(motion: SampledMotion) -> FloatArray:
    assert motion.base_attitude is not None
    return motion.base_attitude.reshape(motion.population, -1)


def _final_attitude(problem: Problem, motion: SampledMotion) -> FloatArray:
    return np.asarray(_attitude(motion)[:, -1])


def _effort(problem: Problem, motion: SampledMotion) -> FloatArray:
    assert motion.tau is not None
    squared = np.sum(motion.tau**2, axis=-1)  # (P, S, Ns)
    times = problem.spline.sample_times  # (S, Ns)
    per_segment = simpson(squared, x=times[None, :, :], axis=-1)  # (P, S)
    return np.asarray(per_segment.sum(axis=1))


DynamicObjective = Callable[[Problem, SampledMotion], FloatArray]

DYNAMIC: dict[str, DynamicObjective] = {
    "base-attitude-final": _final_attitude,
    "effort": _effort,
}
"""The dynamic objectives read from a motion's samples."""

PEAKS: dict[str, str] = {"base-attitude": "base_attitude", "base-moment": "base_moment"}
"""The objectives that are a limit's peak (`jerkplan.limits.Limit.peak`), by limit kind."""

NOMINAL_BOUND = 1.0
"""The bound of a peak objective's nominal limit: any positive value gives the same peak."""

_ATTITUDE = frozenset({"base-attitude", "base-attitude-final"})


@dataclass(frozen=True)
class ObjectiveSet:
    """The objectives of one problem, in order: ``kinds`` (M,)."""

    problem: Problem
    kinds: tuple[str, ...]

    def __post_init__(self) -> None:
        known = {*JERK_OBJECTIVES, *DYNAMIC, *PEAKS}
        unknown = [k for k in self.kinds if k not in known]
        if unknown:
            raise ValueError(f"unknown objective kinds {unknown}")

    @property
    def needs_dynamics(self) -> bool:
        return any(k in DYNAMIC or k in PEAKS for k in self.kinds)

    @property
    def needs_attitude(self) -> bool:
        return any(k in _ATTITUDE for k in self.kinds)

    @property
    def units(self) -> tuple[str, ...]:
        return tuple(UNITS[k] for k in self.kinds)

    def values(self, motion: SampledMotion, limits: LimitSet) -> FloatArray:
        """Every objective of the P motions, shape (P, M), each in its unit.

        limits: the set that judged ``motion`` (`LimitSet.motion`), with a limit set for each
        peak objective's quantity (`peak_problem`): a peak objective is that limit's peak.
        """
        by_kind = {limit.kind: limit for limit in limits.limits}
        columns = []
        for kind in self.kinds:
            if kind in JERK_OBJECTIVES:
                columns.append(objective_values(self.problem.spline, motion.x, kind))
            elif kind in PEAKS:
                columns.append(by_kind[PEAKS[kind]].peak(motion)[:, 0])
            else:
                columns.append(DYNAMIC[kind](self.problem, motion))
        return np.stack(columns, axis=1)


def peak_problem(problem: Problem, kinds: tuple[str, ...]) -> tuple[Problem, tuple[str, ...]]:
    """``problem`` with a nominal limit (`NOMINAL_BOUND`) on the quantity of each peak
    objective of ``kinds`` that the problem does not limit; and those limits' kinds."""
    limits = problem.limits
    nominal = tuple(
        PEAKS[kind]
        for kind in kinds
        if kind in PEAKS and not np.isfinite(getattr(limits, PEAKS[kind]))
    )
    if not nominal:
        return problem, ()
    moment = NOMINAL_BOUND if "base_moment" in nominal else limits.base_moment
    attitude = NOMINAL_BOUND if "base_attitude" in nominal else limits.base_attitude
    nominal_limits = replace(limits, base_moment=moment, base_attitude=attitude)
    return replace(problem, limits=nominal_limits), nominal


class ObjectivesFitness:
    """Fitness of a multi-objective run: X (P, D) -> objectives (P, M) and violations (P, K).

    One `LimitSet` judges the motion for the objectives and the limits by ``rule``
    (`Screen`: the GA's; `jerkplan.limits.Peaks`: the reported front's). A nominal limit added for a
    peak objective (`peak_problem`) is never a violation. Counts the individuals it
    evaluates.
    """

    def __init__(self, problem: Problem, kinds: tuple[str, ...], rule: Rule | None = None) -> None:
        self.problem = problem
        self.objectives = ObjectiveSet(problem, kinds)
        judged, nominal = peak_problem(problem, kinds)
        # effort or the final attitude may read what no limit samples
        self.limits = LimitSet(
            judged,
            Screen() if rule is None else rule,
            dynamics=self.objectives.needs_dynamics,
            attitude=self.objectives.needs_attitude,
        )
        self.data = self.limits.create_data()  # warm starts and work arrays, kept
        self._nominal = [LIMIT_KINDS.index(kind) for kind in nominal]
        self.evaluations = 0

    def motion(self, X: FloatArray) -> SampledMotion:
        """The motion of ``X`` (P, D), judged by the fitness's rule."""
        return self.limits.motion(np.atleast_2d(np.asarray(X, dtype=np.float64)), self.data)

    def __call__(self, X: FloatArray) -> Evaluation:
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        self.evaluations += X.shape[0]
        motion = self.limits.motion(X, self.data)
        violation = self.limits.violations(motion)
        violation[:, self._nominal] = 0.0
        violation[violation <= FEASIBILITY_TOLERANCE] = 0.0
        return Evaluation(
            objectives=self.objectives.values(motion, self.limits), violation=violation
        )


assert {*DYNAMIC, *PEAKS} == set(DYNAMIC_OBJECTIVES), "the schema and the objectives disagree"
