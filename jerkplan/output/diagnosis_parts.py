"""result.json's ``diagnosis`` of an infeasible one-objective solve, built from its typed
record (`jerkplan.planning.infeasible.Diagnosis`, the outcome's ``diagnosis``)."""

from __future__ import annotations

from jerkplan.bound.diagnosis import KinematicDiagnosis
from jerkplan.output.result_schema import (
    DiagnosisInfo,
    DynamicDiagnosisInfo,
    FamilyVerdict,
    KinematicDiagnosisInfo,
    ShortestKinematic,
    TimeScalingInfo,
)
from jerkplan.planning.infeasible import Diagnosis, TimeScaling

_BUDGET = (
    "the search found no motion meeting these limits within its budget; "
    "that is no proof that none exists"
)
_SCALED = (
    "the written motion with every duration times scale meets every limit "
    "at every instant (exact judgement)"
)


def _kinematic(found: KinematicDiagnosis) -> KinematicDiagnosisInfo:
    shortest = found.shortest
    if shortest is not None:
        total = ShortestKinematic(
            feasible_total=shortest.upper,
            infeasible_total=shortest.lower,
            certified=shortest.certified,
            fractions=shortest.fractions.tolist(),
        )
    else:
        total = ShortestKinematic(error=found.shortest_error)
    return KinematicDiagnosisInfo(
        families=list(found.families),
        box_alone_met=found.box_alone_met,
        cannot_be_met_alone=list(found.cannot_be_met_alone),
        cannot_be_met_together=[list(c) for c in found.cannot_be_met_together],
        combinations=[
            FamilyVerdict(families=list(c), met_on_grid=m) for c, m in found.combinations
        ],
        shortest_kinematic_duration=total,
        dynamic="not decided: a dynamic limit is never reported as impossible",
        programmes=found.programmes,
    )


def _scaling(scaling: TimeScaling) -> TimeScalingInfo:
    if scaling.total is None:
        return TimeScalingInfo(total=None, why_not=scaling.why_not)
    return TimeScalingInfo(
        total=scaling.total,
        scale=scaling.scale,
        infeasible_scale=scaling.infeasible_scale,
        meaning=_SCALED,
        judgements=scaling.judgements,
        tolerance=scaling.tolerance,
    )


def diagnosis_info(found: Diagnosis) -> DiagnosisInfo:
    """The ``diagnosis`` block of ``found``."""
    if isinstance(found, KinematicDiagnosis):
        return _kinematic(found)
    scaling = found.time_scaling
    return DynamicDiagnosisInfo(
        not_met_within_budget=list(found.not_met_within_budget),
        meaning=_BUDGET,
        time_scaling=None if scaling is None else _scaling(scaling),
    )
