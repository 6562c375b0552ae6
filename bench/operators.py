"""Operators only the benchmarks compare with, registered in-process by :func:`register`.

They were built into jerkplan up to 0.2.0; no preset uses them, so they live here, next to
the benchmarks whose rows they are (``bench_speed``'s ``ga-shade``, ``bench_pareto``'s
``nsga2-shuffled``, ``nsga2-reference`` and ``nsga2-pymoo-mating``):

- crossover ``shade``: SHADE (Tanabe and Fukunaga 2013), the success-history adaptation that
  jerkplan's ``lshade`` refines. Per target: r_i uniform in {0..H-1}; CR_i ~ Normal(M_CR[r_i],
  0.1) clipped to [0, 1]; F_i ~ Cauchy(M_F[r_i], 0.1), drawn again while <= 0, set to 1 if
  > 1; p_i uniform in [2/P, p_max] and x_pbest among the best max(2, round(p_i P)); then
  ``lshade``'s current-to-pbest/1/bin trial and archive. A slot's update is the weighted
  *arithmetic* mean of the successful CR and the weighted Lehmer mean of their F, with H = P
  slots by default and an archive of P.
- selection ``shuffled-tournament``: the ``nsga2`` preset's mating before
  ``crowded-tournament``: binary tournaments over two random permutations, the smaller rank
  winning (in a front run the rank is the crowded comparison, on the survivors' crowding),
  winner k mated with winner n/2 + k.
- selection ``dominance-tournament`` (``needs_front``): the tournament of Deb's reference
  implementation of NSGA-II (the KanGAL ``nsga2`` C code, ``tselect.c``): the contestant that
  constrained-dominates the other wins; otherwise the larger crowding distance, whichever
  fronts they are in; equal crowding is a fair coin. The pairs and the pairing are
  ``crowded-tournament``'s. pymoo's NSGA-II mates the same way.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field

from jerkplan.ga import pareto, registry
from jerkplan.ga.operators.base import (
    ALL_ENCODINGS,
    REAL_ENCODING,
    Context,
    CrossoverOperator,
    Floats,
    FrontRecord,
    Genome,
    Indices,
    NoSettings,
    Operator,
    OperatorSettings,
    RunInfo,
    SelectionOperator,
)
from jerkplan.ga.operators.lshade import (
    LSHADE,
    LSHADESettings,
    draw_cr,
    draw_f,
    lehmer_mean,
    pbest_trials,
    weights,
)
from jerkplan.ga.operators.nsga2 import consecutive_pairs, contestants


class SHADESettings(OperatorSettings):
    """SHADE's parameters (the paper's values by default)."""

    memory: int | None = Field(
        None, ge=1, le=100_000, description="H, historical memory size (None = population)"
    )
    initial_f: float = Field(0.5, gt=0.0, le=1.0, description="initial M_F")
    initial_cr: float = Field(0.5, ge=0.0, le=1.0, description="initial M_CR")
    p_max: float = Field(0.2, gt=0.0, le=1.0, description="p_i uniform in [2/P, p_max]")
    archive: float = Field(
        1.0, ge=0.0, le=10.0, description="archive size as a multiple of the population"
    )


class SHADE(LSHADE):
    """One run's SHADE: ``lshade``'s state and archive, SHADE 2013's sampling and update."""

    name = "shade"

    def __init__(self, run: RunInfo, settings: SHADESettings) -> None:
        memory = settings.memory or run.population  # may exceed LSHADESettings' bound
        base = LSHADESettings.model_construct(
            memory=memory,
            initial_f=settings.initial_f,
            initial_cr=settings.initial_cr,
            p=settings.p_max,
            archive=settings.archive,
        )
        super().__init__(run, base)
        self.p_max = settings.p_max

    def __call__(self, rng: np.random.Generator, parents: Genome, context: Context) -> Genome:
        """One trial per target, parents (1, n, L) -> trials (1, n, L)."""
        x = self.targets(parents, context)
        n = x.shape[0]
        P = context.population.shape[0]
        r = rng.integers(0, self.size, size=n)
        cr = draw_cr(rng, self.m_cr[r])
        f = draw_f(rng, self.m_f[r])
        p_min = 2.0 / P
        p = rng.uniform(p_min, max(self.p_max, p_min), size=n)
        n_best = np.clip(np.rint(p * P).astype(np.intp), min(2, P), P)
        self.f, self.cr = f, cr
        return pbest_trials(rng, x, context, self.archive, f, cr, n_best)

    def slot_update(self, f: Floats, cr: Floats, delta: Floats) -> tuple[float, float]:
        """(weighted arithmetic mean of CR, weighted Lehmer mean of F); each input (s,)."""
        w = weights(delta)
        return float(np.sum(w * cr)), lehmer_mean(f, w)


def shuffled_tournament(
    rng: np.random.Generator, ranks: Indices, n: int, settings: NoSettings
) -> Indices:
    """n winners (n,) of binary tournaments between consecutive entries of random permutations."""
    P = ranks.shape[0]
    if P == 1:
        return np.zeros(n, dtype=np.intp)
    a, b = contestants(rng, P, n)
    return np.where(ranks[a] <= ranks[b], a, b).astype(np.intp)


def dominance_tournament(
    rng: np.random.Generator, ranks: Indices, n: int, front: FrontRecord, settings: NoSettings
) -> Indices:
    """n winners of Deb's reference-code tournaments over two-permutation pairs, shape (n,).

    a beats b when a constrained-dominates b (and b beats a the other way round); otherwise
    the larger crowding distance wins; equal crowding is decided by a coin, drawn for every
    tournament (one ``rng.random(n)``) so the stream does not depend on the outcomes. The
    winners of tournaments 2k and 2k + 1 are mated (``consecutive_pairs``).
    """
    P = ranks.shape[0]
    if P == 1:
        return np.zeros(n, dtype=np.intp)
    a, b = contestants(rng, P, n)
    coin = rng.random(n) <= 0.5
    dom = pareto.domination_matrix(front.objectives, front.violation)
    crowd = front.crowding
    a_wins = dom[a, b] | (~dom[b, a] & ((crowd[a] > crowd[b]) | ((crowd[a] == crowd[b]) & coin)))
    return consecutive_pairs(np.where(a_wins, a, b).astype(np.intp))


OPERATORS: tuple[Operator[Any], ...] = (
    CrossoverOperator(
        name="shade",
        settings_model=SHADESettings,
        encodings=REAL_ENCODING,
        factory=SHADE,
        n_parents=1,
        n_children=1,
        description="SHADE: DE current-to-pbest/1/bin with success-history adaptation (bench)",
    ),
    SelectionOperator(
        name="shuffled-tournament",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=shuffled_tournament,
        description="binary tournaments over two random permutations (nsga2's before; bench)",
    ),
    SelectionOperator(
        name="dominance-tournament",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=dominance_tournament,
        needs_front=True,
        description="two-permutation binary tournaments by constrained domination, then "
        "crowding, then a coin, Deb's code's pairs (Deb's NSGA-II reference code; bench)",
    ),
)


def register() -> None:
    """Register :data:`OPERATORS` in this process (again is harmless)."""
    for operator in OPERATORS:
        registry.register(operator, replace=True)
