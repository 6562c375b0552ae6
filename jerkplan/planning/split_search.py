"""``split: free``: the segment fractions as decisions of the outer search for the shortest
motion (docs/method.md).

Each candidate split f (m+1 fractions, summing to 1, each at least ``min_segment`` / the
smallest total, so that every segment lasts ``min_segment`` at any total allowed) is scored
cheaply: the kinematic LP bisection's shortest total (`shortest_duration`), and with dynamic
limits the LP's path at that split time-scaled until every limit holds (a judged-feasible
motion; a split whose path meets them at no total scores behind every one that does). The
search is deterministic for a seed: the even split and `RANDOM_STARTS` seeded random splits
(Dirichlet), then a compass search from the best along the directions e_i - e_j, its step
halved from `FIRST_STEP` to `LAST_STEP` (at most `MAX_SCORES` scores in all). The full
search of `shortest_motion` then runs at the best split and at the even one, and the
shorter is the answer: a free split is never longer than the even one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from jerkplan.bound.shortest import shortest_duration
from jerkplan.ga.types import GenerationRecord
from jerkplan.planning.durations import at_durations, at_rest, judge, scale_knots, shortest_scaling
from jerkplan.planning.outcome import SolveOutcome
from jerkplan.planning.shortest_motion import OuterBudget, shortest_motion
from jerkplan.planning.solve import SolveOptions, effective_settings
from jerkplan.planning.timed import ShortestMotion, SplitSearch
from jerkplan.problem.free_durations import FreeDurations
from jerkplan.problem.model import FloatArray, Problem

RANDOM_STARTS = 6
FIRST_STEP = 0.1
LAST_STEP = 2e-3
MAX_SCORES = 150


def project(f: FloatArray, floor: float) -> FloatArray:
    """The point of {g : g_i >= floor, sum g = 1} nearest ``f`` (shape (k,)), Euclidean
    (the sorting projection onto a simplex, Held et al. 1974)."""
    k = f.shape[0]
    mass = 1.0 - k * floor
    y = np.asarray(f, dtype=np.float64) - floor
    u = np.sort(y)[::-1]
    cumulative = np.cumsum(u) - mass
    index = np.arange(1, k + 1)
    rho = int(np.nonzero(u - cumulative / index > 0)[0][-1])
    theta = cumulative[rho] / (rho + 1)
    return np.asarray(np.maximum(y - theta, 0.0) + floor, dtype=np.float64)


def split_score(problem: Problem, free: FreeDurations, fractions: FloatArray) -> float:
    """The shortest total found cheaply at ``fractions`` (module docstring): kinematic LP,
    then with dynamic limits the LP path time-scaled; ``inf`` when the kinematic limits
    cannot be met up to the largest total, or the LP solver fails on some total."""
    high = free.total_max
    top = at_durations(problem, high * fractions)
    try:
        kinematic = shortest_duration(top)
    except RuntimeError:  # HiGHS could not decide some total at this split: pass it by
        return float("inf")
    if kinematic.upper is None or kinematic.x is None or kinematic.upper > high:
        return float("inf")
    start = max(kinematic.upper, free.total_min)
    if not problem.limits.needs_dynamics:
        return start
    if not at_rest(top):
        return high + start
    x_high = scale_knots(top, kinematic.x, high / kinematic.upper)
    if not bool(judge(top, x_high[None, :])[0]):
        return high + start
    s, _ = shortest_scaling(top, x_high, start / high)
    return s * high


def search_split(
    problem: Problem, free: FreeDurations, seed: int
) -> tuple[FloatArray, SplitSearch]:
    """The best split by `split_score` (module docstring) and a record of the search."""
    k = free.n_segments
    floor = min(free.min_segment / free.total_min, 1.0 / k)
    rng = np.random.default_rng(seed)
    scored: dict[tuple[float, ...], float] = {}

    def score(f: FloatArray) -> float:
        key = tuple(np.round(f, 12))
        if key not in scored:
            scored[key] = split_score(problem, free, np.asarray(key))
        return scored[key]

    even = np.full(k, 1.0 / k)
    starts = [even] + [project(rng.dirichlet(np.ones(k)), floor) for _ in range(RANDOM_STARTS)]
    best = min(starts, key=score)
    best_score = score(best)
    directions = [np.eye(k)[i] - np.eye(k)[j] for i in range(k) for j in range(k) if i != j]
    step = FIRST_STEP
    while step >= LAST_STEP and len(scored) < MAX_SCORES:
        trials = [project(best + step * d, floor) for d in directions]
        values = [score(f) for f in trials]
        i = int(np.argmin(values))
        if values[i] < best_score:
            best, best_score = trials[i], values[i]
        else:
            step /= 2.0
    record = SplitSearch(
        seed=seed,
        scored=len(scored),
        floor=floor,
        best_score=best_score if np.isfinite(best_score) else None,
        even_score=score(even) if np.isfinite(score(even)) else None,
    )
    return best, record


def free_split(
    problem: Problem,
    free: FreeDurations,
    options: SolveOptions | OuterBudget,
    on_generation: Callable[[GenerationRecord], None] | None = None,
) -> tuple[ShortestMotion, SolveOutcome, SplitSearch]:
    """The shortest motion over free splits (module docstring), its last solve (as
    `shortest_motion`) and the split search's record."""
    budget = options if isinstance(options, OuterBudget) else OuterBudget(options)
    seed = effective_settings(problem, budget.options).seed
    best, record = search_split(problem, free, seed)
    found, outcome = shortest_motion(problem, free, best, budget, on_generation)
    even = np.full(free.n_segments, 1.0 / free.n_segments)
    if not np.allclose(best, even, rtol=0.0, atol=1e-12) and not budget.spent():
        at_even, at_even_outcome = shortest_motion(problem, free, even, budget, on_generation)
        if at_even.upper is not None and (found.upper is None or at_even.upper < found.upper):
            return at_even, at_even_outcome, replace(record, chosen="even")
    return found, outcome, record
