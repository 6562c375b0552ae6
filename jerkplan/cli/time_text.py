"""The lines ``solve`` and ``evaluate`` print for a result with the time objective (its
``time`` block) and for an infeasible one (its ``diagnosis``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from jerkplan.api import DiagnosisInfo, EvaluatedTime, TimeInfo


def time_lines(block: TimeInfo | EvaluatedTime | None) -> list[str]:
    """The shortest total found and the kinematic lower bound, each said for what it is;
    for an evaluated knot set (``source`` ``knots``), the durations it was judged at
    (nothing without a ``time`` block)."""
    from jerkplan.api import EvaluatedTime

    if block is None:
        return []
    lines = []
    upper = block.total
    split = ", ".join(f"{f:.4g}" for f in block.fractions)
    if isinstance(block, EvaluatedTime):
        tie = block.tie_breaker
        value = float("nan") if tie.value is None else tie.value
        return [
            f"judged at the knots' own durations: total {upper:.6g} s (split {split}); "
            f"{tie.kind} {value:.6g} there"
        ]
    if upper is None:
        lines.append("no motion met every limit within the largest total")
    else:
        lines.append(
            f"shortest duration {upper:.6g} s (split {split}): the written motion meets every "
            "limit at every instant (upper bound)"
        )
    lower = block.lower_bound
    if lower.value:
        what = "certified lower bound" if lower.certified else "not a bound"
        lines.append(
            f"kinematic limits infeasible at {lower.value:.6g} s (LP): {what}"
            + (", bracket within tolerance" if block.bracketed else "")
        )
    tie = block.tie_breaker
    if tie.value is not None:
        lines.append(f"tie-breaker {tie.kind} {tie.value:.6g} at that duration")
    return lines


def diagnosis_lines(block: DiagnosisInfo | None) -> list[str]:
    """What an infeasible result breaks: limits not met within the budget (and the slowed
    motion that meets them), or the kinematic limits the LP proves cannot be met (result.json's
    ``diagnosis``); nothing without one."""
    from jerkplan.api import DynamicDiagnosisInfo

    if block is None:
        return []
    lines = []
    if isinstance(block, DynamicDiagnosisInfo):
        if block.not_met_within_budget:
            lines.append(
                "not met within the search's budget (no proof that they cannot be): "
                + ", ".join(block.not_met_within_budget)
            )
            scaling = block.time_scaling
            if scaling is not None and scaling.total is not None and scaling.scale is not None:
                lines.append(
                    f"the written motion, slowed to a total of {scaling.total:.6g} s (every "
                    f"duration x {scaling.scale:.4g}), meets every limit"
                )
        return lines
    if block.cannot_be_met_alone:
        lines.append(
            "cannot be met on their own (LP, knots in the search box): "
            + ", ".join(block.cannot_be_met_alone)
        )
    if block.cannot_be_met_together:
        groups = "; ".join(" + ".join(group) for group in block.cannot_be_met_together)
        lines.append(f"cannot be met together (LP), each alone can: {groups}")
    return lines
