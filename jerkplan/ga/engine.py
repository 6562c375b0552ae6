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
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga import ranking, registry
from jerkplan.ga.encoding import Encoding
from jerkplan.ga.operators.base import Context, Outcome, Pool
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


@dataclass
class _Population:
    genomes: NDArray[Any]  # (P, L)
    objective: NDArray[np.float64]  # (P,)
    violation: NDArray[np.float64]  # (P, K)
    total: NDArray[np.float64]  # (P,)

    def take(self, idx: NDArray[np.intp]) -> _Population:
        return _Population(
            self.genomes[idx], self.objective[idx], self.violation[idx], self.total[idx]
        )

    @staticmethod
    def concat(a: _Population, b: _Population) -> _Population:
        return _Population(
            np.concatenate([a.genomes, b.genomes]),
            np.concatenate([a.objective, b.objective]),
            np.concatenate([a.violation, b.violation]),
            np.concatenate([a.total, b.total]),
        )


class _Evaluator:
    """Decodes, calls the fitness once per batch, checks shapes, counts evaluations."""

    def __init__(self, fitness: FitnessFunction, encoding: Encoding) -> None:
        self.fitness = fitness
        self.encoding = encoding
        self.count = 0
        self.kinds: int | None = None

    def __call__(self, genomes: NDArray[Any]) -> _Population:
        X = self.encoding.decode(genomes)
        ev: Evaluation = self.fitness(X)
        n = X.shape[0]
        obj = np.asarray(ev.objective, dtype=np.float64)
        viol = np.asarray(ev.violation, dtype=np.float64)
        if viol.ndim == 1 and viol.shape[0] == n:
            viol = viol[:, None]
        if obj.shape != (n,) or viol.ndim != 2 or viol.shape[0] != n:
            raise ValueError(
                f"fitness returned objective {obj.shape} and violation {viol.shape}, "
                f"expected ({n},) and ({n}, K)"
            )
        if self.kinds is None:
            self.kinds = viol.shape[1]
        elif viol.shape[1] != self.kinds:
            raise ValueError(
                f"fitness returned {viol.shape[1]} violation kinds, earlier {self.kinds}"
            )
        self.count += n
        obj, viol, total = ranking.clean(obj, viol)
        return _Population(genomes, obj, viol, total)


def _stats(
    pop: _Population, order: NDArray[np.intp], generation: int, evaluations: int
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
    P = settings.population
    n_off = settings.offspring
    handling = settings.constraint_handling
    weight = settings.penalty_weight

    cx_op = registry.crossover_op(settings.crossover.name)
    start = start_run(settings, encoding, rng, seed, initial)
    matings, genomes, instances = start.matings, start.genomes, start.instances
    select, cross, mutate, invert, survive = instances

    evaluate = _Evaluator(fitness, encoding)
    history: list[GenerationStats] = []
    pop = evaluate(genomes)  # a KeyboardInterrupt here propagates: nothing to return yet
    best_i = int(ranking.order(pop.objective, pop.total, handling, weight)[0])
    best = (
        pop.genomes[best_i].copy(),
        float(pop.objective[best_i]),
        pop.violation[best_i].copy(),
        float(pop.total[best_i]),
    )
    stall = 0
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
            if settings.stall_generations is not None and stall >= settings.stall_generations:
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
            ranks = np.empty(P, dtype=np.intp)
            ranks[order] = np.arange(P, dtype=np.intp)
            idx = select(rng, ranks, matings * cx_op.n_parents)
            mates = idx.reshape(cx_op.n_parents, matings)
            # the parent each child descends from: child c of a mating from its parent c
            lineage = mates[np.minimum(np.arange(cx_op.n_children), cx_op.n_parents - 1)]
            lineage = lineage.T.reshape(-1)[:n_off]
            ctx = Context(
                population=pop.genomes,
                ranks=ranks,
                progress=generation / max(settings.generations - 1, 1),
                encoding=settings.encoding,
                objective=pop.objective,
                violation=pop.total,
                parents=mates,
                lineage=lineage,
                generation=generation,
            )
            children = cross(rng, pop.genomes[mates], ctx)
            kids = children.transpose(1, 0, 2).reshape(-1, encoding.length)[:n_off]
            kids = invert(rng, mutate(rng, kids, ctx), ctx)
            off = evaluate(np.ascontiguousarray(kids))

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
            else:
                stall += 1

            both = _Population.concat(pop, off)
            pool = Pool(
                genomes=both.genomes,
                objective=both.objective,
                violation=both.total,
                lineage=lineage,
                size=P,
                constraint_handling=handling,
                penalty_weight=weight,
                elitism=settings.elitism,
            )
            survivors = survive(rng, pool)
            generation += 1
            outcome = Outcome(
                generation=generation,
                population=pop.genomes,
                objective=pop.objective,
                violation=pop.total,
                parents=mates,
                lineage=lineage,
                children=off.genomes,
                child_objective=off.objective,
                child_violation=off.total,
                survivors=survivors,
                constraint_handling=handling,
                penalty_weight=weight,
            )
            for instance in instances:
                instance.tell(rng, outcome)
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
