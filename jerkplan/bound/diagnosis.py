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

from itertools import combinations
from typing import Any

from jerkplan.bound.program import ConvexProgram
from jerkplan.bound.shortest import shortest_duration
from jerkplan.problem.model import Problem


def diagnose(problem: Problem) -> dict[str, Any]:
    """The diagnosis of ``problem``'s kinematic limits (module docstring), JSON-ready."""
    program = ConvexProgram(problem)
    families = tuple(program.families)
    verdicts: dict[tuple[str, ...], bool] = {}
    for size in range(1, len(families) + 1):
        for combination in combinations(families, size):
            verdicts[combination] = program.feasible(combination)
    alone = [family for family in families if not verdicts[(family,)]]
    minimal = [
        list(combination)
        for combination, met in verdicts.items()
        if not met
        and len(combination) > 1
        and all(verdicts[sub] for sub in combinations(combination, len(combination) - 1))
    ]
    programmes = len(verdicts)
    shortest: dict[str, Any] | None
    try:
        found = shortest_duration(problem)
    except RuntimeError as exc:
        shortest = {"error": str(exc)}
    else:
        programmes += found.programmes
        shortest = {
            "feasible_total": found.upper,
            "infeasible_total": found.lower,
            "certified": found.certified,
            "fractions": found.fractions.tolist(),
        }
    return {
        "families": list(families),
        "box_alone_met": program.feasible(()),
        "cannot_be_met_alone": alone,
        "cannot_be_met_together": minimal,
        "combinations": [
            {"families": list(combination), "met_on_grid": met}
            for combination, met in verdicts.items()
        ],
        "shortest_kinematic_duration": shortest,
        "dynamic": "not decided: a dynamic limit is never reported as impossible",
        "programmes": programmes,
    }
