"""One entry point for a solve, whatever the number of objectives.

One objective: `jerkplan.planning.solve.solve_problem` (bound, restore, search, polish,
certify). Several: `jerkplan.planning.front.solve_front` (a Pareto front, its knee as the
outcome's ``x``). Both return a `SolveOutcome`.
"""

from __future__ import annotations

from collections.abc import Callable

from jerkplan.ga import GenerationRecord
from jerkplan.limits import JudgementCache
from jerkplan.planning.front import solve_front
from jerkplan.planning.outcome import SolveOutcome
from jerkplan.planning.solve import SolveOptions, solve_problem
from jerkplan.problem.model import Problem


def solve(
    problem: Problem,
    options: SolveOptions,
    on_generation: Callable[[GenerationRecord], None] | None = None,
    cache: JudgementCache | None = None,
) -> SolveOutcome:
    """Solve ``problem``: its front when it has several objectives, else its one trajectory.

    ``cache``: the run's cold judgements (see `solve_problem`; a front judges its points
    without one).
    """
    if problem.has_front:
        return solve_front(problem, options, on_generation)
    return solve_problem(problem, options, on_generation, cache)
