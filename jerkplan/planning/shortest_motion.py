"""``objective: time``: the shortest motion that keeps every limit (docs/method.md).

An outer search over the total duration T (the split fixed: even or given) with today's
fixed-duration problem inside (`jerkplan.planning.durations.at_durations`):

1. the kinematic bracket: `jerkplan.bound.shortest.shortest_duration` bisects the linear
   programme of the kinematic limits (q, v, a, jerk) on T; below its ``lower`` no knots meet
   them (the LP is infeasible), so no motion at all does: ``lower`` is a certified lower
   bound on the shortest T whenever feasibility is monotone in T (start and goal at rest);
2. without dynamic limits the LP's knots at its ``upper`` meet every limit at every instant
   (exact judgement): T is bracketed to `RELATIVE_TOLERANCE` both ways;
3. with dynamic limits (torque, base force, moment, attitude), the LP's path is scaled in
   time until it meets every limit (`shortest_scaling`: a judged-feasible motion, the first
   upper bound), then T is bisected between the best upper bound and the largest total at
   which a solve (bound, GA, polish) found nothing, each feasible solve's answer scaled down
   again; at most `MAX_SOLVES` solves. The upper bound is a motion judged feasible; the
   search's failures are no proof, so the certified lower bound stays the kinematic one.

The answer is then solved once more at the upper bound with the jerk objective (the
tie-breaker: the least jerk found at the shortest T), warm-started with the shortest motion,
which stays the answer if that solve finds nothing better.

With an end-effector goal, whose target the kinematic programme relaxes (its path stays
still, at every total: `jerkplan.planning.reach_time`), there is no bracket, and step 3
starts with a solve at the largest total (from the reach start, `jerkplan.planning.reach`),
time-scaled down: scaling keeps the path, so the end pose, and the final positions stay the
inner problem's decisions. With via-points, which pin their knots' times
(`jerkplan.planning.pinned_durations`: the segments after the last via share what is left),
there is no bracket and no scaling either: the first solve is at the largest total, then T is
bisected by solves.

Without rest at the start or goal, time scaling changes the boundary states: no scaling,
the solves go up from the kinematic ``upper`` by `GROWTH` until one is feasible, and the
kinematic ``lower`` is reported as not certified.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from jerkplan.bound.shortest import RELATIVE_TOLERANCE, shortest_duration
from jerkplan.ga.types import GenerationRecord
from jerkplan.limits import JudgementCache
from jerkplan.planning.durations import (
    at_durations,
    at_rest,
    judge,
    scale_knots,
    shortest_scaling,
)
from jerkplan.planning.outcome import SolveOutcome
from jerkplan.planning.pinned_durations import duration_map
from jerkplan.planning.reach_time import relaxed_bracket, unbracketed
from jerkplan.planning.solve import SolveOptions, solve_problem
from jerkplan.planning.timed import ShortestMotion, Step
from jerkplan.problem.free_durations import FreeDurations
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.baseline import baseline_knots
from jerkplan.trajectory.objectives import objective_values

MAX_SOLVES = 8
"""Solves the bisection of T with dynamic limits may spend (the tie-breaker not counted)."""

GROWTH = 1.25
"""Factor by which T grows between solves when time scaling does not apply."""


@dataclass
class OuterBudget:
    """The solve's ``time_limit`` and ``max_evaluations`` shared by every inner solve of an
    outer search, and whether one of them was interrupted (then no further solve starts)."""

    options: SolveOptions
    started: float = field(default_factory=time.perf_counter)
    evaluations: int = 0
    interrupted: SolveOutcome | None = None

    def spent(self) -> bool:
        """Whether no inner solve may start any more."""
        options = self.options
        late = options.time_limit is not None and (
            time.perf_counter() - self.started >= options.time_limit
        )
        used = options.max_evaluations is not None and self.evaluations >= options.max_evaluations
        return late or used or self.interrupted is not None

    def inner(self, knots: FloatArray | None) -> SolveOptions:
        """The options of the next inner solve: what is left of the budget, ``knots``."""
        options = self.options
        time_limit = None
        if options.time_limit is not None:
            time_limit = max(options.time_limit - (time.perf_counter() - self.started), 1e-9)
        evaluations = None
        if options.max_evaluations is not None:
            evaluations = max(options.max_evaluations - self.evaluations, 0)
        return replace(
            options, time_limit=time_limit, max_evaluations=evaluations, knots=knots, prove=False
        )  # the inner solves of an outer search over durations run no tree


def _solve(
    problem: Problem,
    budget: OuterBudget,
    knots: FloatArray | None,
    on_generation: Callable[[GenerationRecord], None] | None,
) -> tuple[SolveOutcome, bool]:
    """Solve ``problem`` (fixed durations) warm-started at ``knots`` within what is left of
    ``budget``; its answer and whether it meets every limit (exact judgement)."""
    cache = JudgementCache(problem)
    outcome = solve_problem(problem, budget.inner(knots), on_generation, cache)
    budget.evaluations += outcome.evaluations
    if outcome.interrupted:
        budget.interrupted = outcome
    return outcome, bool(judge(problem, outcome.x[None, :], cache)[0])


def shortest_motion(
    problem: Problem,
    free: FreeDurations,
    fractions: FloatArray,
    options: SolveOptions | OuterBudget,
    on_generation: Callable[[GenerationRecord], None] | None = None,
) -> tuple[ShortestMotion, SolveOutcome]:
    """The shortest total in [``free.total_min``, ``free.total_max``] at split ``fractions``
    (m+1,) at which a motion meets every limit, that motion (module docstring), and the last
    solve (the tie-breaker at the shortest total, or the solve at the largest)."""
    budget = options if isinstance(options, OuterBudget) else OuterBudget(options)
    fractions = np.asarray(fractions, dtype=np.float64)
    durations = duration_map(problem, free, fractions)  # vias pin their knots' times
    low, high = durations.smallest, free.total_max
    top = at_durations(problem, durations(high))
    # an end-effector goal: the LP relaxes it (no bracket, its path no start); the first
    # solve is at the largest total, from the reach start, and time scaling keeps its end pose
    # (vias: the pinned segments do not scale, the bracket's family is not theirs)
    targets = problem.spline.free_goal or durations.pinned
    kinematic = relaxed_bracket(top, fractions, low) if targets else shortest_duration(top)
    dynamic = problem.limits.needs_dynamics
    scalable = at_rest(top) and not durations.pinned
    certified = kinematic.certified and scalable
    steps: list[Step] = []
    if kinematic.lower > 0.0:
        steps.append(Step(kinematic.lower, False, "lp"))
    if kinematic.upper is not None and not targets:  # a target's bracket solved no LP
        steps.append(Step(kinematic.upper, not dynamic, "lp"))
    solves = judgements = evaluations = 0

    def finish(
        upper: float | None,
        x: FloatArray | None,
        failed: float | None,
        outcome: SolveOutcome | None = None,
    ) -> tuple[ShortestMotion, SolveOutcome]:
        nonlocal solves, evaluations
        total = high if upper is None else upper
        at = at_durations(problem, durations(total))
        tie = None
        if budget.interrupted is not None:  # no tie-breaker: the best so far, as it is
            outcome = budget.interrupted
            x = outcome.x if x is None else x
        elif upper is not None and x is not None:  # the tie-breaker: least jerk at ``upper``
            outcome, feasible = _solve(at, budget, x, on_generation)
            solves += 1
            evaluations += outcome.evaluations
            if feasible:
                x = outcome.x
        elif x is None:
            outcome, _ = _solve(at, budget, None, on_generation)
            solves += 1
            evaluations += outcome.evaluations
            x = outcome.x
        if upper is not None and x is not None:
            tie = float(objective_values(at.spline, x[None, :], at.objective)[0])
        assert outcome is not None  # every branch above solved, or kept the interrupted one
        found = ShortestMotion(
            problem=at, x=np.asarray(x), upper=upper, lower=kinematic.lower,
            lower_certified=certified, kinematic=kinematic, fractions=fractions,
            dynamic=dynamic, search_failed=failed, steps=tuple(steps),
            solves=solves, judgements=judgements, tie_breaker=tie, evaluations=evaluations,
            unbracketed=unbracketed(problem.spline.free_goal, durations) if targets else None,
        )  # fmt: skip
        return found, outcome

    if kinematic.upper is None or kinematic.lower >= high:
        return finish(None, None, None)  # not even the kinematic limits at the largest total
    start = max(kinematic.upper, low)
    x0 = kinematic.x
    if start > kinematic.upper and x0 is not None:  # the smallest total is longer: scale up
        x0 = scale_knots(top, x0, start / kinematic.upper) if scalable else None
    if x0 is None:
        x0 = np.clip(baseline_knots(top.spline), top.search_lower, top.search_upper)
    if not dynamic and not targets:  # (without a bracket, every total is solved for)
        return finish(start, x0, None)

    # the first upper bound: the LP's path, time-scaled until every limit holds
    best: tuple[float, FloatArray] | None = None
    below = max(kinematic.lower, 0.0)
    if scalable and not targets:
        s_high = high / start
        at_high = at_durations(problem, durations(high))
        x_high = scale_knots(top, x0, s_high)
        judgements += 1
        if bool(judge(at_high, x_high[None, :])[0]):
            s, used = shortest_scaling(at_high, x_high, start / high)
            judgements += used
            best = (s * high, scale_knots(top, x_high, s))
            steps.append(Step(best[0], True, "scaled"))
    failed: float | None = None
    candidate = high if targets else start
    guess: FloatArray | None = None if targets else x0
    while solves < MAX_SOLVES and not budget.spent():
        if best is not None:
            if best[0] - max(below, low) <= RELATIVE_TOLERANCE * best[0] or best[0] <= low:
                break
            candidate = 0.5 * (max(below, low) + best[0])
            guess = scale_knots(top, best[1], candidate / best[0]) if scalable else best[1]
        at = at_durations(problem, durations(candidate))
        outcome, feasible = _solve(at, budget, guess, on_generation)
        solves += 1
        evaluations += outcome.evaluations
        steps.append(Step(candidate, feasible, "solve"))
        if not feasible:
            failed = candidate
            below = max(below, candidate)
            if best is None:
                if candidate >= high:
                    break
                candidate = min(candidate * GROWTH, high)
                guess = outcome.x
            continue
        x_found, t_found = outcome.x, candidate
        if scalable and t_found > max(below, low):
            s, used = shortest_scaling(at, x_found, max(below, low) / t_found)
            judgements += used
            if s < 1.0:
                x_found, t_found = scale_knots(top, x_found, s), s * t_found
                steps.append(Step(t_found, True, "scaled"))
        if best is None or t_found < best[0]:
            best = (t_found, x_found)
    if best is None:
        return finish(None, None, failed)
    return finish(best[0], best[1], failed)
