"""The certified lower bound of a problem: its kinematic relaxation, solved exactly.

Dropping the torque and base limits leaves a convex programme in the knot parameters
(`jerkplan.bound.program`). Its optimum is a lower bound on the objective of every trajectory
that meets the problem's limits on its grid with knots in its search box: the bound is over
the problem as posed, box included (the GA searches that box). When the minimiser also meets
the dynamic limits it is the global optimum of the whole problem (`certified`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jerkplan.bound.program import ConvexProgram
from jerkplan.bound.solution import BoundStatus
from jerkplan.limits import Certify, JudgementCache, LimitSet
from jerkplan.problem.model import FloatArray, Problem


@dataclass(frozen=True)
class KinematicBound:
    """The kinematic lower bound of one problem.

    Attributes:
        status: "optimal" (``value`` is certified), "infeasible" (no knots in the search box
            meet the position, velocity and acceleration limits on the grid, so the problem
            as posed has no feasible trajectory), or "unsupported" (the solver could not
            certify an optimum; ``message`` says why).
        value: the lower bound in the objective's unit (rad/s^3, or rad^2/s^5), or None.
        x: knots attaining it, shape (D,), or None.
        message: what happened.
        binding_family: for "infeasible", the first affine limit kind whose addition makes
            the programme infeasible, adding them in `LIMIT_KINDS` order ("q", "v", "a"), or
            "search box" when the box alone admits nothing. None otherwise.
    """

    status: BoundStatus
    value: float | None
    x: FloatArray | None
    message: str
    binding_family: str | None = None


def _binding_family(program: ConvexProgram) -> str:
    """First affine limit kind, added in `LIMIT_KINDS` order, that leaves no feasible knots."""
    for count in range(1, len(program.families) + 1):
        families = program.families[:count]
        if not program.feasible(families):
            return families[-1]
    return "search box"


def kinematic_bound(problem: Problem) -> KinematicBound:
    """Solve the kinematic relaxation of ``problem`` to its certified optimum.

    Args:
        problem: any problem; torque, base force, moment and attitude limits are ignored.

    Returns:
        the bound. For ``segment-peak-sum`` and ``peak`` the value is the LP optimum with the
        quintic's peak made exact by cutting planes (it is at most the exact objective of
        ``x`` and within 1e-9 of it); for ``squared-integral`` it is the QP optimum certified
        to 1e-6 relative by its Frank-Wolfe gap, or "unsupported" when that fails.
    """
    program = ConvexProgram(problem)
    solution = program.solve()
    if solution.status == "infeasible":
        family = _binding_family(program)
        names = {limit.kind: limit.quantity for limit in program.limit_set.affine}
        name = names.get(family, family)
        return KinematicBound(
            status="infeasible",
            value=None,
            x=None,
            message=(
                f"no knots in the search box meet the kinematic limits on the grid; "
                f"adding the {name} limits makes it so"
                if family != "search box"
                else "no knots meet the kinematic limits; the search box is what binds"
            ),
            binding_family=family,
        )
    if solution.status != "optimal" or solution.value is None or solution.x is None:
        return KinematicBound("unsupported", None, None, solution.message)
    return KinematicBound("optimal", solution.value, solution.x, solution.message)


def certified(problem: Problem, bound: KinematicBound, cache: JudgementCache | None = None) -> bool:
    """Whether the bound's knots meet every limit of ``problem``, dynamic ones included.

    If they do, the bound is attained by a feasible trajectory: it is the global optimum of
    the whole problem. Judged by the `Certify` rule, the polish's: every limit at every
    instant, the dynamic ones searched where they can come near their bound and the attitude
    with its integration error estimate added (so a certified optimum meets the report's
    error-controlled attitude). ``cache``: the run's cold judgements (`JudgementCache`),
    where the polish's start finds this judgement.
    """
    if bound.status != "optimal" or bound.x is None:
        return False
    limit_set = LimitSet(problem, Certify())
    motion = limit_set.motion(np.asarray(bound.x)[None, :], limit_set.create_data(cache))
    return bool(limit_set.feasible(motion)[0])
