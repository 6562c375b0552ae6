"""What a solve found: one `SolveOutcome` for one objective or several.

A problem with one objective gives one trajectory; a problem with several gives a Pareto
front (`Front`), held by the same outcome, whose ``x`` is then the front's knee. Everything
that does not depend on the number of objectives (settings, search, bound, evaluations,
stop reason) is read from the outcome alike; the writers, the figures and the result table
ask ``outcome.front`` only for what a front adds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jerkplan.bound.branch import Proof
from jerkplan.bound.lp import KinematicBound
from jerkplan.ga import GASettings, SearchResult, pareto
from jerkplan.local import PolishResult, RestoreResult
from jerkplan.planning.infeasible import Diagnosis
from jerkplan.planning.timed import TimeSearch
from jerkplan.problem.model import FloatArray


@dataclass(frozen=True)
class Incumbent:
    """The best answer so far, each time it improved.

    Attributes:
        evaluations: evaluations spent when it was found.
        seconds: time since the solve started (``time.perf_counter``; not reproducible).
        objective: its exact objective.
        violation: its largest normalised violation (0 = feasible).
        source: the step that produced it.
    """

    evaluations: int
    seconds: float
    objective: float
    violation: float
    source: str


@dataclass(frozen=True)
class Front:
    """The Pareto front of a solve with several objectives, judged exactly.

    Attributes:
        kinds: the objectives, (M,).
        x: the front's knots, shape (F, D), sorted by the first objective.
        objectives: shape (F, M), in the objectives' units.
        violation: total normalised violation, shape (F,) (all 0 when ``feasible``).
        feasible: the front is of feasible points; when False it is one least-violating point.
        knee: row of the knee in ``x`` (`jerkplan.ga.pareto.knee_index`).
        hypervolume: of the front against ``reference`` (M,): `summary_reference`.
        jerk_optimum: the single-objective jerk optimum when the LP certified it, else None.
        seeded: what the front run's initial population was seeded with, in order.
        polished: the jerk end was polished and merged back.
    """

    kinds: tuple[str, ...]
    x: FloatArray
    objectives: FloatArray
    violation: FloatArray
    feasible: bool
    knee: int
    hypervolume: float
    reference: FloatArray
    jerk_optimum: float | None
    seeded: tuple[str, ...]
    polished: bool

    def ends(self) -> dict[str, int]:
        """Row of the point best in each objective, by kind."""
        return {kind: int(np.argmin(self.objectives[:, m])) for m, kind in enumerate(self.kinds)}


def summary_reference(objectives: FloatArray) -> FloatArray:
    """The reference point of a front's summary hypervolume, shape (M,): per objective, the
    front's nadir plus 10 % of its range (plus 1e-9 of the nadir's size, so that a front of
    one point, or one flat in an objective, still has a positive hypervolume)."""
    nadir = objectives.max(axis=0)
    span = np.ptp(objectives, axis=0)
    return np.asarray(nadir + 0.1 * span + 1e-9 * (1.0 + np.abs(nadir)))


@dataclass(frozen=True)
class SolveOutcome:
    """What a solve found.

    Attributes:
        x: the chosen decision vector, shape (D,) (for a front: its knee's, ``front.x[knee]``).
        settings: the GA settings actually used (overrides applied).
        ga: the GA run, or None when none was needed: the kinematic problem was proved
            infeasible, the LP optimum meets every limit (``certified``, unless
            ``force_search``), the start reached the target gap, or the budget ran out.
        bound: the kinematic LP relaxation (for a front: of its jerk objective, which bounds
            any front's jerk end).
        polished: the polish that produced ``x``, or else the last one run; None when none
            (a front's end polish is ``front.polished``).
        certified: ``x`` is the LP optimum and meets every limit: the global optimum (never
            for a front's knee).
        interrupted: the user stopped the run; ``x`` is the best found so far.
        source: which step produced ``x`` (``lower-bound``, ``restored``, ``knots``,
            ``polish``, ``ga``, ``baseline``; ``front`` for a front's knee).
        evaluations: trajectories evaluated in all (GA, seeding, restoration, polish,
            certification).
        stop_reason: why the solve stopped (`jerkplan.output.result_parts.ga_block` lists
            the values).
        restoration: the feasibility restoration of the start, when it broke a limit.
        start: the polish of the start (the LP optimum or the warm-start knots), or None.
        trace: every improvement of the incumbent, in order (one objective only).
        front: the Pareto front, for a problem with several objectives; else None.
        proof: the branch and bound run beside the search, against ``x``'s objective; None
            when no tree ran (``proof_skipped`` says why, when the rule skipped it).
        proof_skipped: why the solve's rule ran no tree (`jerkplan.planning.proving`).
        proof_seconds: seconds from the solve's start to the proof (``time.perf_counter``;
            not reproducible), or None when none came.
        time: the outer search over durations, for a problem with the time objective
            (its ``problem`` is the one at the written durations); else None.
        diagnosis: why a one-objective answer is infeasible (not for an interrupted one),
            else None.
    """

    x: FloatArray
    settings: GASettings
    ga: SearchResult | None
    bound: KinematicBound
    polished: PolishResult | None
    certified: bool
    interrupted: bool
    source: str
    evaluations: int
    stop_reason: str = "generations"
    restoration: RestoreResult | None = None
    start: PolishResult | None = None
    trace: tuple[Incumbent, ...] = ()
    front: Front | None = None
    proof: Proof | None = None
    proof_skipped: str | None = None
    proof_seconds: float | None = None
    time: TimeSearch | None = None
    diagnosis: Diagnosis | None = None

    @property
    def kinematically_infeasible(self) -> bool:
        return self.bound.status == "infeasible"


def front_outcome(
    kinds: tuple[str, ...],
    X: FloatArray,
    F: FloatArray,
    violation: FloatArray,
    feasible: bool,
    knee: int,
    *,
    settings: GASettings,
    ga: SearchResult | None,
    bound: KinematicBound,
    evaluations: int,
    interrupted: bool,
    stop_reason: str,
    jerk_optimum: float | None = None,
    seeded: tuple[str, ...] = (),
    polished: bool = False,
    time: TimeSearch | None = None,
) -> SolveOutcome:
    """The outcome of a front of points ``X`` (F, D) with objectives ``F`` (F, M) and
    violations (F,) (`Front` says the rest): its knee as ``x``, its hypervolume against
    `summary_reference` (0 when not ``feasible``)."""
    reference = summary_reference(F)
    front = Front(
        kinds=kinds,
        x=X,
        objectives=F,
        violation=violation,
        feasible=feasible,
        knee=knee,
        hypervolume=pareto.hypervolume(F, reference) if feasible else 0.0,
        reference=reference,
        jerk_optimum=jerk_optimum,
        seeded=seeded,
        polished=polished,
    )
    return SolveOutcome(
        x=X[knee],
        settings=settings,
        ga=ga,
        bound=bound,
        polished=None,
        certified=False,
        interrupted=interrupted,
        source="front",
        evaluations=evaluations,
        stop_reason=stop_reason,
        front=front,
        time=time,
    )
