"""The lines ``solve`` prints for a result with the time objective (its ``time`` block)."""

from __future__ import annotations

from typing import Any


def time_lines(block: dict[str, Any]) -> list[str]:
    """The shortest total found and the kinematic lower bound, each said for what it is;
    for an evaluated knot set (``source`` ``knots``), the durations it was judged at."""
    lines = []
    upper = block.get("total")
    split = ", ".join(f"{f:.4g}" for f in block.get("fractions", []))
    if block.get("source") == "knots":
        tie = block.get("tie_breaker", {})
        return [
            f"judged at the knots' own durations: total {upper:.6g} s (split {split}); "
            f"{tie.get('kind')} {tie.get('value', float('nan')):.6g} there"
        ]
    if upper is None:
        lines.append("no motion met every limit within the largest total")
    else:
        lines.append(
            f"shortest duration {upper:.6g} s (split {split}): the written motion meets every "
            "limit at every instant (upper bound)"
        )
    lower = block.get("lower_bound", {})
    if lower.get("value"):
        what = "certified lower bound" if lower.get("certified") else "not a bound"
        lines.append(
            f"kinematic limits infeasible at {lower['value']:.6g} s (LP): {what}"
            + (", bracket within tolerance" if block.get("bracketed") else "")
        )
    tie = block.get("tie_breaker", {})
    if tie.get("value") is not None:
        lines.append(f"tie-breaker {tie['kind']} {tie['value']:.6g} at that duration")
    return lines


def diagnosis_lines(block: dict[str, Any]) -> list[str]:
    """Which kinematic limits cannot be met (proved by the LP) and the shortest total at
    which they all can (result.json's ``diagnosis``)."""
    lines = []
    broken = block.get("not_met_within_budget") or []
    if broken:
        lines.append(
            "not met within the search's budget (no proof that they cannot be): "
            + ", ".join(broken)
        )
        scaling = block.get("time_scaling") or {}
        if scaling.get("total") is not None:
            lines.append(
                f"the written motion, slowed to a total of {scaling['total']:.6g} s (every "
                f"duration x {scaling['scale']:.4g}), meets every limit"
            )
    alone = block.get("cannot_be_met_alone") or []
    together = block.get("cannot_be_met_together") or []
    if alone:
        lines.append(
            "cannot be met on their own (LP, knots in the search box): " + ", ".join(alone)
        )
    if together:
        groups = "; ".join(" + ".join(group) for group in together)
        lines.append(f"cannot be met together (LP), each alone can: {groups}")
    return lines
