"""The lines ``solve`` prints for a result with the time objective (its ``time`` block)."""

from __future__ import annotations

from typing import Any


def time_lines(block: dict[str, Any]) -> list[str]:
    """The shortest total found and the kinematic lower bound, each said for what it is."""
    lines = []
    upper = block.get("total")
    split = ", ".join(f"{f:.4g}" for f in block.get("fractions", []))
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
