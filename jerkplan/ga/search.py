"""The GA's one search loop, for one objective or a Pareto front of several.

A generation: order the population (the `~jerkplan.ga.goals.Goal`: Deb's rules or the
penalty for one objective, constrained domination and crowding for a front), select parents,
recombine, mutate, invert, decode, evaluate the offspring in one fitness call, then let the
survival operator (``replacement``: ``generational``, ``plus``, ``parent``, ``nsga2`` or a
plug-in, see :mod:`jerkplan.ga.operators.survival`) choose the next population from parents
and offspring, and tell every operator the :class:`~jerkplan.ga.operators.base.Outcome`.
The stop rules are `jerkplan.ga.termination`'s.

Every operator is started afresh for each run (:meth:`~jerkplan.ga.operators.base.Operator.start`),
so stateful operators share nothing between runs. Every random draw comes from one
``numpy.random.Generator(seed)``, in a fixed order, so a seed fixes the whole run bit for bit.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga.encoding import Encoding
from jerkplan.ga.generation import (
    Evaluator,
    Members,
    breed,
    breed_unique,
    survive,
    tell_operators,
)
from jerkplan.ga.goals import Goal, ParetoFront, SingleObjective
from jerkplan.ga.settings import GASettings
from jerkplan.ga.startup import start_run
from jerkplan.ga.termination import Progress, Termination
from jerkplan.ga.types import Evaluation, GenerationRecord, History, SearchResult, StopReason

Floats = NDArray[np.float64]


def _unpacker(objectives: int) -> Callable[[Evaluation, int], tuple[Floats, Floats]]:
    """Reads a fitness's `Evaluation` of n points as objectives (n, M) and violation (n, K)."""

    def unpack(ev: Evaluation, n: int) -> tuple[Floats, Floats]:
        F = np.asarray(ev.objectives, dtype=np.float64)
        viol = np.asarray(ev.violation, dtype=np.float64)
        if F.ndim == 1:
            F = F[:, None]
        if viol.ndim == 1 and viol.shape[0] == n:
            viol = viol[:, None]
        if F.shape != (n, objectives) or viol.ndim != 2 or viol.shape[0] != n:
            raise ValueError(
                f"fitness returned objectives {F.shape} and violation {viol.shape}, "
                f"expected ({n}, {objectives}) and ({n}, K)"
            )
        return F, viol

    return unpack


def run_ga(
    fitness: Callable[[Floats], Evaluation],
    lower: Floats,
    upper: Floats,
    settings: GASettings,
    *,
    seed: int,
    objectives: int = 1,
    initial: Floats | None = None,
    on_generation: Callable[[GenerationRecord], None] | None = None,
    deadline: float | None = None,
    max_evaluations: int | None = None,
    termination: Termination | None = None,
) -> SearchResult:
    """Minimise ``fitness`` over the box [lower, upper] (each shape (D,)).

    objectives: M, the columns of the fitness's ``objectives``; 1 returns the best
        individual, more the approximated Pareto front (see `SearchResult`).
    initial: shape (k, D), k <= population, individuals placed first in the initial
        population (clipped to the box; binary codings round them to the nearest level).
    on_generation: called after every generation (the initial population is generation 1).
    deadline: a ``time.perf_counter()`` value; no generation starts after it
        (``stop_reason="time-limit"``; the one stop rule that is not reproducible).
    max_evaluations: fitness evaluations allowed; no generation starts that would exceed
        it (``stop_reason="max-evaluations"``). The initial population is always evaluated.
    termination: the stop criteria; by default `Termination.of` the settings, ``deadline``
        and ``max_evaluations``.
    seed: overrides ``settings.seed`` (the CLI passes the resolved one); it is returned in
        the result. A KeyboardInterrupt after the initial population has been evaluated ends
        the run with the best so far and ``stop_reason="interrupted"``; before, it
        propagates.

    Raises:
        ValueError: the fitness returns another number of objectives than ``objectives``,
            or ``settings.target`` is set for a front (it has no scalar objective to reach).
    """
    if termination is None:
        termination = Termination.of(
            settings, objectives=objectives, deadline=deadline, max_evaluations=max_evaluations
        )
    encoding = Encoding(settings.encoding, np.asarray(lower), np.asarray(upper), settings.bits)
    rng = np.random.default_rng(seed)
    start = start_run(settings, encoding, rng, seed, initial)
    evaluate = Evaluator(fitness, _unpacker(objectives), encoding)
    pop = evaluate(start.genomes)  # a KeyboardInterrupt here propagates: nothing to return yet
    goal: Goal = (
        SingleObjective(settings, pop, evaluate.count)
        if objectives == 1
        else ParetoFront(settings, objectives, evaluate.count)
    )
    history: list[GenerationRecord] = []
    stop: StopReason = "generations"
    generation = 1
    crowding: Floats | None = None  # the survivors' crowding in the last pool (needs_front)

    def record(order: NDArray[np.intp]) -> None:
        history.append(goal.record(pop, order, generation, evaluate.count))
        if on_generation is not None:
            on_generation(history[-1])

    try:
        order = goal.order(pop)
        record(order)
        while True:
            progress = Progress(
                generation=generation,
                evaluations=evaluate.count,
                next_cost=settings.offspring,
                stalled_generations=goal.stalled_generations,
                stalled_evaluations=evaluate.count - goal.stalled_evaluations_since,
                best_objective=goal.best_feasible_objective,
            )
            reason = termination.reason(progress)
            if reason is not None:
                stop = reason
                break
            seen = goal.seen(pop, order)
            make = breed_unique if settings.eliminate_duplicates else breed
            brood = make(rng, start, settings, encoding, pop, order, seen, generation, crowding)
            off = evaluate(brood.genomes)
            goal.offspring(off, evaluate.count)
            both = Members.concat(pop, off)
            view = goal.pool(both)
            survivors = survive(rng, start, settings, both, brood, view.objective, view.objectives)
            generation += 1
            P = pop.genomes.shape[0]
            tell_operators(
                rng, start, settings, generation, pop, seen, brood, off, view.objective[P:],
                survivors,
            )  # fmt: skip
            if start.select_needs_front and view.crowding is not None:
                crowding = view.crowding[survivors]
            pop = both.take(survivors)
            order = goal.order(pop)
            record(order)
    except KeyboardInterrupt:
        stop = "interrupted"

    found = goal.result(pop)
    return SearchResult(
        x=encoding.decode(found.members.genomes),
        objectives=found.members.objectives,
        violation=found.members.violation,
        feasible=found.feasible,
        history=History(tuple(history)),
        evaluations=evaluate.count,
        generations_run=len(history),
        stop_reason=stop,
        seed=seed,
        reference=found.reference,
    )
