"""Which kinematic limits cannot be met, alone or together, and from what total they can.

When the kinematic programme of a problem is infeasible, `diagnose` decides every non-empty
combination of its set kinematic families (q, v, a, jerk; the search box always held) by
one linear programme each on the sample grid: a combination the programme rejects cannot
be met by any motion (the samples are a subset of every instant), so "cannot be met" is
proved; "met" means knots exist that meet it at the samples. It reports the families that
cannot be met alone and the smallest combinations that cannot (every proper subset met),
and, with `jerkplan.bound.shortest.shortest_duration`, the shortest total (split kept) at
which every kinematic limit can be met. Dynamic limits (torque, base) are not decided here:
they are never reported as impossible. Cost: at most 2^4 - 1 = 15 small programmes plus the
bisection's (about 15), stated in the result.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

from jerkplan.bound.program import ConvexProgram
from jerkplan.bound.shortest import ShortestDuration, shortest_duration
from jerkplan.problem.model import Problem


@dataclass(frozen=True)
class KinematicDiagnosis:
    """Which kinematic families can be met, alone and together (module docstring).

    Attributes:
        families: the set kinematic families, in the programme's order.
        box_alone_met: knots in the search box exist at all.
        cannot_be_met_alone: the families no knots meet on their own.
        cannot_be_met_together: the smallest combinations no knots meet (every proper
            subset met).
        combinations: every non-empty combination and whether knots meet it on the grid.
        shortest: the kinematic bisection of the total (split kept), or None when the LP
            solver failed (``shortest_error``).
        shortest_error: the solver's message then.
        programmes: linear programmes solved in all.
    """

    families: tuple[str, ...]
    box_alone_met: bool
    cannot_be_met_alone: tuple[str, ...]
    cannot_be_met_together: tuple[tuple[str, ...], ...]
    combinations: tuple[tuple[tuple[str, ...], bool], ...]
    shortest: ShortestDuration | None
    shortest_error: str | None
    programmes: int


def diagnose(problem: Problem) -> KinematicDiagnosis:
    """The diagnosis of ``problem``'s kinematic limits (module docstring)."""
    program = ConvexProgram(problem)
    families = tuple(program.families)
    verdicts: dict[tuple[str, ...], bool] = {}
    for size in range(1, len(families) + 1):
        for combination in combinations(families, size):
            verdicts[combination] = program.feasible(combination)
    alone = tuple(family for family in families if not verdicts[(family,)])
    minimal = tuple(
        combination
        for combination, met in verdicts.items()
        if not met
        and len(combination) > 1
        and all(verdicts[sub] for sub in combinations(combination, len(combination) - 1))
    )
    programmes = len(verdicts)
    found: ShortestDuration | None = None
    error = None
    try:
        found = shortest_duration(problem)
    except RuntimeError as exc:
        error = str(exc)
    else:
        programmes += found.programmes
    return KinematicDiagnosis(
        families=families,
        box_alone_met=program.feasible(()),
        cannot_be_met_alone=alone,
        cannot_be_met_together=minimal,
        combinations=tuple(verdicts.items()),
        shortest=found,
        shortest_error=error,
        programmes=programmes,
    )
