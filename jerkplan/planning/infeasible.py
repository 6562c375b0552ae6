"""Why a one-objective solve ended infeasible, as typed records (`SolveOutcome.diagnosis`).

A kinematically infeasible problem is diagnosed by `jerkplan.bound.diagnosis.diagnose`
(`KinematicDiagnosis`); an answer broken by a limit the search could not meet by
`jerkplan.planning.dynamic_diagnosis.dynamic_diagnosis` (`DynamicDiagnosis`).
`jerkplan.output.diagnosis_parts` writes either as result.json's ``diagnosis``.
"""

from __future__ import annotations

from dataclasses import dataclass

from jerkplan.bound.diagnosis import KinematicDiagnosis


@dataclass(frozen=True)
class BrokenLimit:
    """A limit an answer breaks: its kind, what it bounds (in words), its largest normalised
    violation, and the worst sampled value beyond it (``excess``, in ``unit``)."""

    kind: str
    quantity: str
    violation: float
    excess: float
    unit: str


@dataclass(frozen=True)
class TimeScaling:
    """The written motion slowed down until it meets every limit.

    Attributes:
        total: s, the total at which it does; None when it does not apply (``why_not``).
        why_not: why time scaling does not apply or did not succeed, else None.
        scale: the factor on every duration that meets every limit (judged).
        infeasible_scale: the largest factor judged not to.
        judgements: exact judgements of one trajectory spent.
        tolerance: the judgement's feasibility tolerance.
    """

    total: float | None
    why_not: str | None = None
    scale: float | None = None
    infeasible_scale: float | None = None
    judgements: int = 0
    tolerance: float = 0.0


@dataclass(frozen=True)
class DynamicDiagnosis:
    """The limits an infeasible answer breaks (not met within the search's budget, no
    proof), in order, and the time scaling that meets them, or None when nothing is broken."""

    not_met_within_budget: tuple[str, ...]
    time_scaling: TimeScaling | None


Diagnosis = KinematicDiagnosis | DynamicDiagnosis
"""What `SolveOutcome.diagnosis` holds."""
