"""One entry point for a solve, whatever its objectives.

The time objective (alone or in a jerk-time front): `jerkplan.planning.time_objective.
solve_time` (an outer search over durations, recorded in ``outcome.time``). Several jerk
objectives: `jerkplan.planning.front.solve_front` (a Pareto front, its knee as the outcome's
``x``). One: `jerkplan.planning.solve.solve_problem` (bound, restore, search, polish,
certify), its infeasible answer diagnosed (``outcome.diagnosis``). All return a
`SolveOutcome`; `jerkplan.solve`, the command line and the sweep reach each through here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from jerkplan.bound.diagnosis import diagnose
from jerkplan.ga import GenerationRecord
from jerkplan.limits import JudgementCache
from jerkplan.planning.dynamic_diagnosis import dynamic_diagnosis
from jerkplan.planning.front import solve_front
from jerkplan.planning.outcome import SolveOutcome
from jerkplan.planning.report import build_report
from jerkplan.planning.solve import SolveOptions, solve_problem
from jerkplan.planning.time_objective import solve_time
from jerkplan.problem.free_durations import TIME_OBJECTIVE
from jerkplan.problem.model import Problem


def solve(
    problem: Problem,
    options: SolveOptions,
    on_generation: Callable[[GenerationRecord], None] | None = None,
    cache: JudgementCache | None = None,
) -> SolveOutcome:
    """Solve ``problem`` (module docstring).

    ``cache``: the run's cold judgements of ``problem`` (see `solve_problem`; a front and an
    outer search over durations judge other problems without it).
    """
    if TIME_OBJECTIVE in problem.objectives:
        return solve_time(problem, options, on_generation)
    if problem.has_front:
        return solve_front(problem, options, on_generation)
    outcome = solve_problem(problem, options, on_generation, cache)
    if outcome.interrupted:
        return outcome
    if outcome.kinematically_infeasible:  # which kinematic limits, and from what total
        return replace(outcome, diagnosis=diagnose(problem))
    if not build_report(problem, outcome.x, cache).feasible:  # what would meet them
        return replace(outcome, diagnosis=dynamic_diagnosis(problem, outcome.x, cache))
    return outcome
