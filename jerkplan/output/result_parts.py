"""The parts of result.json that a solve adds, built from its typed outcome.

`ga_block` gives the ``ga`` block (of one objective or a front), `solve_parts` and `front_parts` the
top-level keys a solve adds besides it (``bound``, ``polish``, ``restoration``, ``source``,
``evaluations``, ``stop_reason``, ``infeasible_limits``; a front's ``front``, ``source`` and
``evaluations``), each as the `ResultFile` model of that key, so that nothing between the
solver and the file is an untyped mapping. ``evaluate`` and ``bound`` add none of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from pydantic import BaseModel

from jerkplan.bound.proof import proof_document
from jerkplan.ga.settings import GASettings
from jerkplan.limits import JudgementCache
from jerkplan.output.diagnosis_parts import diagnosis_info
from jerkplan.output.result_schema import (
    BoundInfo,
    BrokenLimit,
    DiagnosisInfo,
    FrontEnd,
    FrontHistory,
    FrontInfo,
    GaBlock,
    History,
    PolishInfo,
    ProofInfo,
    RestorationInfo,
    TimeInfo,
)
from jerkplan.output.time_parts import Headline, headline, time_info
from jerkplan.planning.objectives import UNITS
from jerkplan.planning.outcome import SolveOutcome
from jerkplan.planning.solve import infeasibility
from jerkplan.problem.model import FloatArray, Problem

__all__ = [
    "SolveParts",
    "front_block",
    "front_parts",
    "ga_block",
    "solve_parts",
]

M = TypeVar("M", bound=BaseModel)

_NO_HISTORY = History(best=[], mean=[], best_violation=[], feasible_fraction=[])


def _finite_list(values: FloatArray) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in values]


def _ga_block(
    settings: GASettings,
    *,
    seed: int,
    generations_run: int,
    evaluations: int,
    stop_reason: str,
    best_objective: float | None,
    feasible: bool | None,
    history: History,
) -> GaBlock:
    """The ``ga`` block: the settings' preset, size and resolved values, and the run's."""
    return GaBlock(
        seed=seed,
        preset=settings.preset,
        population=settings.population,
        generations=settings.generations,
        generations_run=generations_run,
        evaluations=evaluations,
        stop_reason=stop_reason,
        best_objective=best_objective,
        feasible=feasible,
        settings=settings.resolved(),
        history=history,
    )


def ga_block(outcome: SolveOutcome) -> GaBlock:
    """The ``ga`` block; with the seed and settings also when the GA did not run.

    A GA that was not needed has ``generations_run`` 0, empty histories and ``stop_reason``
    ``certified`` (the LP optimum meets every limit), ``kinematically-infeasible``,
    ``target-gap`` (the polished start was within ``ga.target_gap`` of the bound),
    ``time-limit`` or ``max-evaluations`` (spent before the GA), or ``interrupted`` (before
    its first population was judged). A GA that ran stops on ``generations``, ``stall``,
    ``target``, ``target-gap``, ``time-limit``, ``max-evaluations`` or ``interrupted``; a
    front's on ``generations``, ``hypervolume-stall``, ``time-limit``, ``max-evaluations``
    or ``interrupted``, its evaluations being the whole solve's and its histories in the
    ``front`` block.
    """
    result, settings = outcome.ga, outcome.settings
    if outcome.front is not None:
        return _ga_block(
            settings, seed=settings.seed,
            generations_run=0 if result is None else result.generations_run,
            evaluations=outcome.evaluations, stop_reason=outcome.stop_reason,
            best_objective=None, feasible=outcome.front.feasible, history=_NO_HISTORY,
        )  # fmt: skip
    if result is None:
        return _ga_block(
            settings, seed=settings.seed, generations_run=0, evaluations=0,
            stop_reason=outcome.stop_reason, best_objective=None, feasible=None,
            history=_NO_HISTORY,
        )  # fmt: skip
    history = result.history
    return _ga_block(
        settings,
        seed=result.seed,
        generations_run=result.generations_run,
        evaluations=result.evaluations,
        stop_reason=outcome.stop_reason,
        best_objective=result.best_objective,
        feasible=result.feasible,
        history=History(
            best=_finite_list(history.best_objective),
            mean=_finite_list(history.mean_objective),
            best_violation=_finite_list(history.best_violation),
            feasible_fraction=_finite_list(history.feasible_fraction),
        ),
    )


@dataclass(frozen=True)
class SolveParts:
    """The top-level keys of result.json a solve adds besides ``ga``; a None attribute is a
    key that this kind of solve does not write (``fields`` leaves it out)."""

    source: str
    evaluations: int
    bound: BoundInfo | None = None
    polish: PolishInfo | None = None
    restoration: RestorationInfo | None = None
    stop_reason: str | None = None
    infeasible_limits: tuple[BrokenLimit, ...] = ()
    front: FrontInfo | None = None
    one_objective: bool = True
    proof: ProofInfo | None = None
    proof_skipped: str | None = None
    time: TimeInfo | None = None
    headline: Headline | None = None
    """A one-objective time result's ``objective``, ``lower_bound`` and ``gap``: they
    replace the summary's own (and ``certified`` is false)."""
    diagnosis: DiagnosisInfo | None = None

    def fields(self) -> dict[str, Any]:
        """The keys to set on `ResultFile`, as its models."""
        more: dict[str, Any] = {} if self.time is None else {"time": self.time}
        if self.headline is not None:
            more.update(
                objective=self.headline.objective,
                lower_bound=self.headline.lower_bound,
                gap=self.headline.gap,
                certified=False,
            )
        if self.diagnosis is not None:
            more["diagnosis"] = self.diagnosis
        if not self.one_objective:
            return {
                "front": self.front, "source": self.source, "evaluations": self.evaluations,
                **more,
            }  # fmt: skip
        fields: dict[str, Any] = {
            "bound": self.bound,
            "polish": self.polish,
            "restoration": self.restoration,
            "source": self.source,
            "evaluations": self.evaluations,
            "stop_reason": self.stop_reason,
        }
        if self.infeasible_limits:
            fields["infeasible_limits"] = list(self.infeasible_limits)
        if self.proof is not None:
            fields["proof"] = self.proof
        if self.proof_skipped is not None:
            fields["proof_skipped"] = self.proof_skipped
        return {**fields, **more}


def _as(model: type[M], record: object) -> M:
    """A solver's record (a dataclass) as its result.json ``model``, read by attribute."""
    return model.model_validate(record, from_attributes=True)


def solve_parts(
    outcome: SolveOutcome, problem: Problem | None = None, cache: JudgementCache | None = None
) -> SolveParts:
    """The bound, the restoration, the polish, where ``x`` came from, why the solve stopped
    and, for an infeasible result (given ``problem``), what it breaks (judged with the run's
    ``cache``, if given)."""
    restoration, polished = outcome.restoration, outcome.polished
    broken = () if problem is None else infeasibility(problem, outcome.x, cache)
    return SolveParts(
        source=outcome.source,
        evaluations=outcome.evaluations,
        bound=_as(BoundInfo, outcome.bound),
        polish=None if polished is None else _as(PolishInfo, polished),
        restoration=None if restoration is None else _as(RestorationInfo, restoration),
        stop_reason=outcome.stop_reason,
        infeasible_limits=tuple(_as(BrokenLimit, entry) for entry in broken),
        proof=None if outcome.proof is None else ProofInfo(**proof_document(outcome.proof)),
        proof_skipped=outcome.proof_skipped,
        time=None if outcome.time is None else time_info(outcome.time),
        headline=None if outcome.time is None else headline(outcome.time),
        diagnosis=None if outcome.diagnosis is None else diagnosis_info(outcome.diagnosis),
    )


def front_parts(problem: Problem, outcome: SolveOutcome, pick: int, front_file: Path) -> SolveParts:
    """A front result's ``front`` block (of point ``pick``), ``source`` and ``evaluations``."""
    return SolveParts(
        source="front",
        evaluations=outcome.evaluations,
        front=front_block(problem, outcome, pick, front_file),
        one_objective=False,
        time=None if outcome.time is None else time_info(outcome.time),
    )


def _finite(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


def front_block(problem: Problem, outcome: SolveOutcome, pick: int, file: Path) -> FrontInfo:
    """The ``front`` block of the picked point's result.json (``outcome.front`` set)."""
    front = outcome.front
    assert front is not None, "a front block needs a front"
    history = outcome.ga.history if outcome.ga is not None else ()
    return FrontInfo(
        objectives=list(front.kinds),
        units=[UNITS[k] for k in front.kinds],
        file=file.name,
        size=int(front.x.shape[0]),
        feasible=front.feasible,
        pick=int(pick),
        knee=int(front.knee),
        values=[float(v) for v in front.objectives[pick]],
        ends={
            kind: FrontEnd(point=row, values=[float(v) for v in front.objectives[row]])
            for kind, row in front.ends().items()
        },
        hypervolume=float(front.hypervolume),
        reference=[float(v) for v in front.reference],
        jerk_objective=problem.objective,
        jerk_lower_bound=_finite(outcome.bound.value),
        jerk_optimum=_finite(front.jerk_optimum),
        seeded=list(front.seeded),
        polished_jerk_end=front.polished,
        problem=problem.path.name,
        history=FrontHistory(
            hypervolume=[float(h.hypervolume) for h in history],
            front_size=[int(h.front_size) for h in history],
            evaluations=[int(h.evaluations) for h in history],
        ),
    )
