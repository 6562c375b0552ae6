"""result.json's ``time`` block and headline keys of a solve with the time objective, built
from its typed record (`jerkplan.planning.timed.TimeSearch`, the outcome's ``time``); and the
``time`` block of an ``evaluate`` of such a problem (`evaluated_time`, from
`jerkplan.planning.evaluation.KnotTime`)."""

from __future__ import annotations

from dataclasses import dataclass

from jerkplan.bound.shortest import RELATIVE_TOLERANCE
from jerkplan.output.result_schema import (
    EvaluatedTime,
    Objective,
    PinnedDurations,
    SplitSearchInfo,
    TieBreaker,
    TimeInfo,
    TimeLowerBound,
    TimeStep,
    TimeUpperBound,
)
from jerkplan.planning.evaluation import KnotTime
from jerkplan.planning.timed import TimeSearch
from jerkplan.problem.free_durations import TIME_OBJECTIVE

_UPPER = "a total at which the written motion meets every limit at every instant (exact judgement)"
_LOWER = (
    "below it no knots meet the kinematic limits even at the samples (the linear "
    "programme is infeasible)"
)


_KNOTS = "the durations the evaluated knots were planned at (read with them), not searched"


def _lower_meaning(certified: bool, split: str) -> str:
    """What the kinematic lower bound of the ``time`` block means."""
    if not certified:
        return _LOWER + "; not a bound: the start or goal moves, so time scaling does not apply"
    if split == "free":
        return _LOWER + " at the chosen split only; the split was searched, not bounded"
    return _LOWER + "; feasibility is monotone in T, so no shorter motion exists at this split"


def time_info(search: TimeSearch) -> TimeInfo:
    """The ``time`` block: which total is which bound, and how it was found."""
    found, split = search.shortest, search.split
    total = found.upper
    upper = _UPPER + "; the shortest found, not proved shortest" if found.dynamic else _UPPER
    certified = found.lower_certified and split != "free"
    info = TimeInfo(
        total=total,
        durations=None if total is None else found.problem.spline.durations.tolist(),
        split=split,
        fractions=found.fractions.tolist(),
        upper_bound=TimeUpperBound(value=total, meaning=upper),
        lower_bound=TimeLowerBound(
            value=found.lower,
            certified=certified,
            limits="kinematic (q, v, a, jerk)",
            meaning=_lower_meaning(found.lower_certified, split),
        ),
        tolerance=RELATIVE_TOLERANCE,
        bracketed=total is not None
        and certified
        and total - found.lower <= RELATIVE_TOLERANCE * total,
        search_failed_at=found.search_failed,
        tie_breaker=TieBreaker(kind=found.problem.objective, value=found.tie_breaker),
        solves=found.solves,
        evaluations=found.evaluations,
        programmes=found.kinematic.programmes,
        judgements=found.judgements,
        steps=[TimeStep.model_validate(step, from_attributes=True) for step in found.steps],
    )
    more: dict[str, object] = {}  # the keys only some searches write, each a typed value
    if found.unbracketed is not None:  # no programme solved: the bound is 0, and why
        more["lower_bound"] = TimeLowerBound(
            value=0.0,
            certified=True,
            limits="kinematic (q, v, a, jerk)",
            meaning="no total excluded, no programme solved: "
            + "; ".join(found.unbracketed.reasons),
        )
        pinned = found.unbracketed
        if pinned.offset is not None and pinned.slope is not None:
            more["pinned"] = PinnedDurations(
                offset=pinned.offset.tolist(),
                slope=pinned.slope.tolist(),
                smallest=pinned.smallest,
                meaning="durations at total T: offset + T slope (s); the segments before the "
                "last via keep their nominal durations",
            )
    if search.split_search is not None:
        more["split_search"] = SplitSearchInfo.model_validate(
            search.split_search, from_attributes=True
        )
    if search.front_totals is not None:
        more["front_totals"] = list(search.front_totals)
        if total is not None:
            more["front_durations_of_point"] = "total (column time) times fractions"
    return info.model_copy(update=more)


@dataclass(frozen=True)
class Headline:
    """result.json's ``objective``, ``lower_bound`` and ``gap`` of a one-objective time
    result (``certified`` is then false): the shortest total, and the kinematic lower bound
    where it bounds every motion (certified, at a split that is not searched)."""

    objective: Objective
    lower_bound: float | None
    gap: float | None


def headline(search: TimeSearch) -> Headline:
    """The headline keys of ``search``'s result (`Headline`)."""
    found = search.shortest
    upper = found.upper
    bounds = found.lower_certified and found.lower > 0.0 and search.split != "free"
    lower = found.lower if bounds else None
    gap = None if upper is None or lower is None else (upper - lower) / lower
    value = upper if upper is not None else found.problem.spline.durations.sum()
    return Headline(Objective(kind=TIME_OBJECTIVE, value=float(value)), lower, gap)


def evaluated_time(record: KnotTime) -> EvaluatedTime:
    """The ``time`` block of an evaluated knot set: the durations it was judged at
    (``source`` ``knots``), and its jerk objective there as ``tie_breaker``."""
    return EvaluatedTime(
        total=record.total,
        durations=record.durations.tolist(),
        split=record.split,
        fractions=record.fractions.tolist(),
        tie_breaker=TieBreaker(kind=record.jerk_kind, value=record.jerk),
        source="knots",
        meaning=_KNOTS,
    )


def evaluated_objective(block: EvaluatedTime) -> Objective:
    """result.json's ``objective`` of an evaluated knot set of the time objective: its
    total, s."""
    return Objective(kind=TIME_OBJECTIVE, value=block.total)
