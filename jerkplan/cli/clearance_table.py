"""The clearance limit's bodies and pairs, as ``validate`` shows them."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from rich.table import Table
from rich.text import Text

if TYPE_CHECKING:
    from collections.abc import Sequence

    from jerkplan.api import Problem


class _Pair(Protocol):
    """A category's closest pair, as the report gives it (`LimitReport.pairs`)."""

    @property
    def first(self) -> str: ...

    @property
    def second(self) -> str: ...

    @property
    def time(self) -> float: ...

    @property
    def distance(self) -> float: ...

    @property
    def lower_bound(self) -> float: ...

    @property
    def required(self) -> float: ...


_CATEGORIES = ("spacecraft", "self", "zones")


def clearance_table(problem: Problem) -> Table | None:
    """Per category the clearance required and the pairs checked; then every pair left out
    and why (``constant``: its distance never changes; ``touching``: never apart). None
    without a clearance limit."""
    geometry, required = problem.clearance, problem.limits.clearance
    if geometry is None or required is None:
        return None
    table = Table(title="clearance", title_justify="left")
    for column in ("category", "required [m]", "pairs"):
        table.add_column(column)
    for k, name in enumerate(_CATEGORIES):
        pairs = [
            f"{a}-{b}"
            for (a, b), c in zip(geometry.names, geometry.category, strict=True)
            if c == k
        ]
        value = required[k]
        table.add_row(
            name, "-" if value == float("inf") else f"{value:g}", Text(", ".join(pairs) or "-")
        )
    for excluded in geometry.excluded:
        reason = f"left out: {excluded.reason} ({excluded.distance:.4g} m)"
        table.add_row("-", "-", Text(f"{excluded.first}-{excluded.second} {reason}"))
    return table


def clearance_where(pairs: Sequence[_Pair]) -> str:
    """`` (A and B at 6.2 s)``: the pair of a broken clearance closest below its
    requirement, for an infeasible result's message; empty when none is."""
    short = [pair for pair in pairs if pair.lower_bound < pair.required]
    if not short:
        return ""
    worst = min(short, key=lambda pair: pair.distance - pair.required)
    return f" ({worst.first} and {worst.second} at {worst.time:.4g} s)"
