"""The GA engine: one population array, one fitness call per generation.

A generation: rank the population (Deb's rules or penalty), select parents, recombine,
mutate, invert, decode, evaluate the offspring, then let the survival operator
(``replacement``: ``generational``, ``plus``, ``parent`` or a plug-in, see
:mod:`jerkplan.ga.operators.survival`) choose the next population from parents and
offspring, and tell every operator the :class:`~jerkplan.ga.operators.base.Outcome`.

Every operator is started afresh for each run (:meth:`~jerkplan.ga.operators.base.Operator.start`),
so stateful operators share nothing between runs. Every random draw comes from one
``numpy.random.Generator(seed)``, in a fixed order, so a seed fixes the whole run bit for bit.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga import ranking
from jerkplan.ga.encoding import Encoding
from jerkplan.ga.generation import (
    Evaluator,
    Members,
    breed,
    breed_unique,
    survive,
    tell_operators,
)
from jerkplan.ga.settings import GASettings
from jerkplan.ga.startup import start_run
from jerkplan.ga.types import (
    Evaluation,
    FitnessFunction,
    GAResult,
    GenerationStats,
    History,
    StopReason,
)


def _unpack(ev: Evaluation, n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The objective as one column (n, 1) and the violation (n, K) of a fitness's Evaluation."""
    obj = np.asarray(ev.objective, dtype=np.float64)
    viol = np.asarray(ev.violation, dtype=np.float64)
    if viol.ndim == 1 and viol.shape[0] == n:
        viol = viol[:, None]
    if obj.shape != (n,) or viol.ndim != 2 or viol.shape[0] != n:
        raise ValueError(
            f"fitness returned objective {obj.shape} and violation {viol.shape}, "
            f"expected ({n},) and ({n}, K)"
        )
    return obj[:, None], viol


def _stats(
    pop: Members, order: NDArray[np.intp], generation: int, evaluations: int
) -> GenerationStats:
    b = int(order[0])
    finite = pop.objective[np.isfinite(pop.objective)]
    return GenerationStats(
        generation=generation,
        evaluations=evaluations,
        best_objective=float(pop.objective[b]),
        best_violation=float(pop.total[b]),
        mean_objective=float(finite.mean()) if finite.size else float("nan"),
        feasible_fraction=float(np.mean(pop.total == 0.0)),
    )


def run_ga(
    fitness: FitnessFunction,
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    settings: GASettings,
    *,
    seed: int,
    initial: NDArray[np.float64] | None = None,
    on_generation: Callable[[GenerationStats], None] | None = None,
    deadline: float | None = None,
    max_evaluations: int | None = None,
) -> GAResult:
    """Minimise ``fitness`` over the box [lower, upper] (each shape (D,)).

    initial: shape (k, D), k <= population, individuals placed first in the initial
        population (clipped to the box; binary codings round them to the nearest level).
    on_generation: called after every generation (the initial population is generation 1).
    deadline: a ``time.perf_counter()`` value; no generation starts after it
        (``stop_reason="time-limit"``; the one stop rule that is not reproducible).
    max_evaluations: fitness evaluations allowed; no generation starts that would exceed
        it (``stop_reason="max-evaluations"``). The initial population is always evaluated.
    seed: overrides ``settings.seed`` (the CLI passes the resolved one); it is returned in
        the result. A KeyboardInterrupt after the initial population has been evaluated ends
        the run with the best so far and ``stop_reason="interrupted"``; before that, it
        propagates.
    """
    encoding = Encoding(settings.encoding, np.asarray(lower), np.asarray(upper), settings.bits)
    rng = np.random.default_rng(seed)
    n_off = settings.offspring
    handling = settings.constraint_handling
    weight = settings.penalty_weight

    start = start_run(settings, encoding, rng, seed, initial)
    evaluate = Evaluator(fitness, _unpack, encoding)
    history: list[GenerationStats] = []
    pop = evaluate(start.genomes)  # a KeyboardInterrupt here propagates: nothing to return yet
    best_i = int(ranking.order(pop.objective, pop.total, handling, weight)[0])
    best = (
        pop.genomes[best_i].copy(),
        float(pop.objective[best_i]),
        pop.violation[best_i].copy(),
        float(pop.total[best_i]),
    )
    stall = 0  # generations without a significant improvement of the best
    improved_at = evaluate.count  # evaluations when the best last improved significantly
    stop: StopReason = "generations"
    generation = 1

    def reached_target() -> bool:
        return settings.target is not None and best[3] == 0.0 and best[1] <= settings.target

    try:
        order = ranking.order(pop.objective, pop.total, handling, weight)
        history.append(_stats(pop, order, generation, evaluate.count))
        if on_generation is not None:
            on_generation(history[-1])
        while True:
            if reached_target():
                stop = "target"
                break
            if settings.stall_reached(stall, evaluate.count - improved_at):
                stop = "stall"
                break
            if generation >= settings.generations:
                stop = "generations"
                break
            if max_evaluations is not None and evaluate.count + n_off > max_evaluations:
                stop = "max-evaluations"
                break
            if deadline is not None and time.perf_counter() >= deadline:
                stop = "time-limit"
                break
            make = breed_unique if settings.eliminate_duplicates else breed
            brood = make(rng, start, settings, encoding, pop, order, pop.objective, generation)
            off = evaluate(brood.genomes)

            o_best = int(ranking.order(off.objective, off.total, handling, weight)[0])
            if ranking.is_better(
                float(off.objective[o_best]),
                float(off.total[o_best]),
                best[1],
                best[3],
                handling,
                weight,
            ):
                improved = _significant(
                    float(off.objective[o_best]),
                    float(off.total[o_best]),
                    best[1],
                    best[3],
                    settings.stall_tolerance,
                )
                best = (
                    off.genomes[o_best].copy(),
                    float(off.objective[o_best]),
                    off.violation[o_best].copy(),
                    float(off.total[o_best]),
                )
                stall = 0 if improved else stall + 1
                improved_at = evaluate.count if improved else improved_at
            else:
                stall += 1

            both = Members.concat(pop, off)
            survivors = survive(rng, start, settings, both, brood, both.objective)
            generation += 1
            tell_operators(
                rng,
                start,
                settings,
                generation,
                pop,
                pop.objective,
                brood,
                off,
                off.objective,
                survivors,
            )
            pop = both.take(survivors)
            order = ranking.order(pop.objective, pop.total, handling, weight)
            history.append(_stats(pop, order, generation, evaluate.count))
            if on_generation is not None:
                on_generation(history[-1])
    except KeyboardInterrupt:
        stop = "interrupted"

    return GAResult(
        best_x=encoding.decode(best[0][None, :])[0],
        best_objective=best[1],
        best_violation=best[2],
        feasible=best[3] == 0.0,
        history=History(
            best_objective=np.array([h.best_objective for h in history]),
            mean_objective=np.array([h.mean_objective for h in history]),
            best_violation=np.array([h.best_violation for h in history]),
            feasible_fraction=np.array([h.feasible_fraction for h in history]),
        ),
        evaluations=evaluate.count,
        generations_run=len(history),
        stop_reason=stop,
        seed=seed,
    )


def _significant(obj: float, cv: float, best_obj: float, best_cv: float, tol: float) -> bool:
    """Whether an improvement over the best exceeds the relative stall tolerance."""
    if best_cv > 0.0:
        return cv < best_cv * (1.0 - tol) or cv == 0.0
    return best_obj - obj > tol * max(abs(best_obj), 1e-300)
