"""What a solve with the ``time`` objective found, as typed records (no solver inside).

`SolveOutcome.time` carries a `TimeSearch`; `jerkplan.output.time_parts` turns it into
result.json's ``time`` block (`jerkplan.output.result_schema.TimeInfo`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from jerkplan.bound.shortest import ShortestDuration
from jerkplan.problem.model import FloatArray, Problem

How = Literal["lp", "scaled", "solve"]
Split = Literal["even", "given", "free"]


@dataclass(frozen=True)
class Step:
    """One total tried: ``how`` is ``lp`` (the kinematic bisection's verdict), ``scaled``
    (a feasible motion time-scaled and judged), or ``solve`` (a solve's answer judged)."""

    total: float
    feasible: bool
    how: How


@dataclass(frozen=True)
class Unbracketed:
    """Why a search over the total had no kinematic bracket (an end-effector goal, which the
    programme relaxes, or vias pinning knot times), and with vias the durations' map:
    ``d(T) = offset + T slope`` (each (m+1,), s), ``smallest`` the smallest total (s)."""

    reasons: tuple[str, ...]
    offset: FloatArray | None = None
    slope: FloatArray | None = None
    smallest: float = 0.0


@dataclass(frozen=True)
class ShortestMotion:
    """The shortest motion found at one split (`jerkplan.planning.shortest_motion`).

    Attributes:
        problem: the problem at the chosen durations (fixed; its jerk objective).
        x: the knots, shape (D,): feasible at ``upper`` when ``upper`` is not None, else the
            least-violating answer of a solve at the largest total.
        upper: s, a total at which ``x`` meets every limit (exact judgement); None if none
            was found up to the largest total.
        lower: s, the kinematic LP's infeasible total (0 when unknown).
        lower_certified: ``lower`` bounds every motion (monotone feasibility).
        kinematic: the kinematic bisection.
        fractions: the split, (m+1,).
        dynamic: the problem has dynamic limits (torque, base).
        search_failed: s, the largest total at which a solve found nothing (no proof).
        steps: every total judged, in order.
        solves, judgements: solves run (the tie-breaker included) and scaling judgements.
        tie_breaker: the jerk objective of ``x`` at ``upper``, or None.
        evaluations: trajectories evaluated by the solves.
        unbracketed: why no kinematic bracket was solved, or None when one was.
    """

    problem: Problem
    x: FloatArray
    upper: float | None
    lower: float
    lower_certified: bool
    kinematic: ShortestDuration
    fractions: FloatArray
    dynamic: bool
    search_failed: float | None
    steps: tuple[Step, ...]
    solves: int
    judgements: int
    tie_breaker: float | None = None
    evaluations: int = 0
    unbracketed: Unbracketed | None = None

    @property
    def feasible(self) -> bool:
        return self.upper is not None


@dataclass(frozen=True)
class SplitSearch:
    """The search of a free split (`jerkplan.planning.split_search`): its seed, the splits
    scored, the fraction floor, the best and the even split's scores (s; None when not
    finite), and which of the two full searches was chosen (``searched`` or ``even``)."""

    seed: int
    scored: int
    floor: float
    best_score: float | None
    even_score: float | None
    chosen: Literal["searched", "even"] = "searched"


@dataclass(frozen=True)
class TimeSearch:
    """The outer search over durations of a solve with the time objective.

    Attributes:
        problem: the problem at the written motion's durations (fixed; jerk objective).
        shortest: the shortest motion (for a front: its short end).
        split: the problem's split, ``even``, ``given`` or ``free``.
        split_search: the free split's search, or None.
        front_totals: s, the totals a jerk-time front was solved at, or None (no front).
    """

    problem: Problem
    shortest: ShortestMotion
    split: Split
    split_search: SplitSearch | None = None
    front_totals: tuple[float, ...] | None = None
