"""L-SHADE's parameter adaptation for DE (Tanabe and Fukunaga 2014), on a fixed population.

R. Tanabe and A. S. Fukunaga, "Improving the search performance of SHADE using linear
population size reduction", IEEE CEC 2014, pp. 1658-1665 (Algorithm 1 there). A stateful
crossover (``crossover: lshade``), one instance per run, for ``selection: permutation``
(every individual is a target once per generation) and ``replacement: parent`` (a trial
replaces its target unless worse); that is the default preset's recombination.

It is L-SHADE's Algorithm 1 without line 35, the linear population size reduction: the
engine's population has a fixed size (``population``), and at the sizes our problem files
give (100 individuals for 30,000 evaluations) a population shrinking from 100 to 4 did no
better in a prototype than the fixed one (docs/operators.md, "L-SHADE"). What differs from
SHADE 2013 (bench/operators.py, which bench_speed compares with) is the paper's section III
(its "SHADE 1.1"):

- a small memory, H = 6 slots, all starting at M_F = M_CR = 0.5;
- M_CR is the *weighted Lehmer* mean of the successful CR (SHADE 2013: the weighted
  arithmetic mean), and a slot gets the *terminal value* (here NaN) when its M_CR is
  already terminal or every successful CR was 0; a target whose slot is terminal draws
  CR = 0 (only its forced gene j_rand mutates);
- p fixed at 0.11 (SHADE 2013: p_i uniform in [2/P, 0.2]); the archive holds up to
  round(2.6 P) replaced targets (SHADE 2013: P).

Per target x_i (all vectors in the unit box): r_i uniform in {0..H-1};
CR_i = 0 if M_CR[r_i] is terminal, else Normal(M_CR[r_i], 0.1) clipped to [0, 1];
F_i ~ Cauchy(M_F[r_i], 0.1), drawn again while F_i <= 0, set to 1 if F_i > 1;
x_pbest uniform among the best max(2, round(p P)) (the run's ranking);
v = x_i + F_i (x_pbest - x_i) + F_i (x_r1 - x_r2), r1 from the population, r2 from the
population joined with the archive, r1, r2, i distinct (current-to-pbest/1); a gene pushed
below 0 (above 1) is set halfway between x_i and that bound; binomial crossover at CR_i with
one forced gene j_rand.

After survival (``tell``) a trial is *successful* when it survived and is strictly better
than its target under the run's constraint handling. Its improvement |delta f| is
f(target) - f(trial) when both have the same total violation (under Deb's rules, both
feasible or equally infeasible), and the violation decrease when the trial wins on violation
(Deb's rules: a smaller total violation wins whatever the objective); under the static
penalty it is the decrease of the penalised objective (:func:`improvement`; an infinite
improvement, from a target whose fitness was NaN or inf, takes all the weight, shared
equally among such trials). The targets of successful trials join the archive (random
members dropped past its capacity). If any trial succeeded, slot k becomes

    M_F[k]  = sum w_j F_j^2 / sum w_j F_j,
    M_CR[k] = terminal if M_CR[k] is terminal or max CR_j = 0,
              else sum w_j CR_j^2 / sum w_j CR_j,          w_j = |delta f_j| / sum |delta f|,

and k moves to the next slot, cycling through the H slots.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from jerkplan.ga.operators.base import (
    REAL_ENCODING,
    Context,
    CrossoverOperator,
    Floats,
    Genome,
    Indices,
    OperatorSettings,
    Outcome,
    RunInfo,
)


class LSHADESettings(OperatorSettings):
    """L-SHADE's parameters (the paper's values by default)."""

    memory: int = Field(6, ge=1, le=100_000, description="H, historical memory size")
    initial_f: float = Field(0.5, gt=0.0, le=1.0, description="initial M_F")
    initial_cr: float = Field(0.5, ge=0.0, le=1.0, description="initial M_CR")
    p: float = Field(0.11, gt=0.0, le=1.0, description="fraction of the best used as pbest")
    archive: float = Field(
        2.6, ge=0.0, le=10.0, description="archive size as a multiple of the population"
    )


def draw_f(rng: np.random.Generator, location: Floats, scale: float = 0.1) -> Floats:
    """F ~ Cauchy(location, scale), drawn again while <= 0, truncated to 1. Shape of location."""
    f = location + scale * rng.standard_cauchy(location.shape[0])
    bad = np.flatnonzero(f <= 0.0)
    while bad.size:  # a loop over redraws of the non-positive ones, not over individuals
        f[bad] = location[bad] + scale * rng.standard_cauchy(bad.size)
        bad = bad[f[bad] <= 0.0]
    out: Floats = np.minimum(f, 1.0)
    return out


def draw_cr(rng: np.random.Generator, location: Floats, scale: float = 0.1) -> Floats:
    """CR ~ Normal(location, scale) clipped to [0, 1]. Shape of location."""
    out: Floats = np.clip(location + scale * rng.standard_normal(location.shape[0]), 0.0, 1.0)
    return out


def donors(
    rng: np.random.Generator, targets: Indices, P: int, union: int
) -> tuple[Indices, Indices]:
    """r1 (n,) in 0..P-1 and r2 (n,) in 0..union-1, with r1, r2 and the target distinct.

    Drawn uniformly from the allowed values by shifting a draw from a range shortened by the
    excluded indices past them (needs P >= 2 and union >= 3).
    """
    n = targets.shape[0]
    r1: Indices = np.asarray(rng.integers(0, max(P - 1, 1), size=n), dtype=np.intp)
    r1 = np.where(r1 >= targets, r1 + 1, r1)
    lo, hi = np.minimum(targets, r1), np.maximum(targets, r1)
    r2: Indices = np.asarray(rng.integers(0, max(union - 2, 1), size=n), dtype=np.intp)
    r2 = np.where(r2 >= lo, r2 + 1, r2)
    r2 = np.where(r2 >= hi, r2 + 1, r2)
    return r1, np.minimum(r2, union - 1)


def pbest_trials(
    rng: np.random.Generator,
    x: Floats,
    context: Context,
    archive: Floats,
    f: Floats,
    cr: Floats,
    n_best: Indices,
) -> Genome:
    """DE/current-to-pbest/1/bin trials of targets x (n, L), shape (1, n, L).

    x_pbest uniform among the best n_best[i] (the context's ranks); r1 from the population,
    r2 from the population joined with ``archive`` (a, L), r1, r2 and the target distinct;
    v = x + F (x_pbest - x) + F (x_r1 - x_r2), a gene pushed below 0 (above 1) set halfway
    between x and that bound; binomial crossover at rate cr with one forced gene j_rand.
    f, cr, n_best: shape (n,). The targets' population indices are ``context.parents[0]``.
    """
    n, L = x.shape
    pop = context.population
    P = pop.shape[0]
    order = np.argsort(context.ranks, kind="stable")
    pbest = pop[order[(rng.random(n) * n_best).astype(np.intp)]]
    union = np.concatenate([pop, archive]) if archive.shape[0] else pop
    r1, r2 = donors(rng, context.parents[0], P, union.shape[0])
    fc = f[:, None]
    v = x + fc * (pbest - x) + fc * (pop[r1] - union[r2])
    v = np.where(v < 0.0, 0.5 * x, v)
    v = np.where(v > 1.0, 0.5 * (x + 1.0), v)
    take = rng.random((n, L)) < cr[:, None]
    take[np.arange(n), rng.integers(0, L, size=n)] = True
    out: Genome = np.where(take, v, x)[None, :, :]
    return out


def improvement(outcome: Outcome) -> Floats:
    """|delta f| of each child over its own parent, shape (n,) (meaningful where better).

    Deb's rules: the violation decrease where the violations differ, else the objective
    decrease. Penalty: the decrease of objective + weight * violation.
    """
    po, pc = outcome.parent_objective, outcome.parent_violation
    co, cc = outcome.child_objective, outcome.child_violation
    with np.errstate(invalid="ignore", over="ignore"):
        if outcome.constraint_handling == "penalty":
            w = outcome.penalty_weight
            out: Floats = (po + w * pc) - (co + w * cc)
        else:
            out = np.where(cc != pc, pc - cc, po - co)
    return np.abs(out)


def lehmer_mean(values: Floats, weights: Floats) -> float:
    """Weighted Lehmer mean sum w v^2 / sum w v of values (s,) with weights (s,) summing to 1."""
    return float(np.sum(weights * values * values) / np.sum(weights * values))


def weights(delta: Floats) -> Floats:
    """w_j = |delta f_j| / sum |delta f|, shape (s,); infinite improvements share all weight."""
    inf = np.isinf(delta)
    w = inf.astype(np.float64) if inf.any() else np.asarray(delta, dtype=np.float64)
    total = float(w.sum())
    out: Floats = w / total if total > 0.0 else np.full(w.shape[0], 1.0 / w.shape[0])
    return out


def memory_update(f: Floats, cr: Floats, delta: Floats, old_cr: float) -> tuple[float, float]:
    """New (M_CR, M_F) of a slot from the successful trials' F, CR, |delta f| (each (s,)).

    M_CR is NaN (terminal) if ``old_cr`` is NaN or every successful CR is 0.
    """
    w = weights(delta)
    terminal = bool(np.isnan(old_cr)) or float(np.max(cr)) == 0.0
    return (float("nan") if terminal else lehmer_mean(cr, w)), lehmer_mean(f, w)


class LSHADE:
    """One run's L-SHADE: memories ``m_f``, ``m_cr`` (H,; NaN = terminal), slot ``k``, and
    ``archive`` (a, L) of replaced targets; ``f``, ``cr`` (n,) are the last generation's."""

    name = "lshade"

    def __init__(self, run: RunInfo, settings: LSHADESettings) -> None:
        self.size = settings.memory
        self.m_f: Floats = np.full(self.size, settings.initial_f)
        self.m_cr: Floats = np.full(self.size, settings.initial_cr)
        self.k = 0
        self.archive: Floats = np.empty((0, run.length))
        self.capacity = round(settings.archive * run.population)
        self.p = settings.p
        self.f: Floats = np.empty(0)
        self.cr: Floats = np.empty(0)

    def targets(self, parents: Genome, context: Context) -> Floats:
        """The targets (n, L) of parents (1, n, L); ValueError without their indices."""
        x: Floats = parents[0]
        n = x.shape[0]
        if context.parents.shape != (1, n):
            raise ValueError(
                f"{self.name} needs the targets' population indices, context.parents {(1, n)}, "
                f"found {context.parents.shape}"
            )
        return x

    def __call__(self, rng: np.random.Generator, parents: Genome, context: Context) -> Genome:
        """One trial per target, parents (1, n, L) -> trials (1, n, L)."""
        x = self.targets(parents, context)
        n = x.shape[0]
        P = context.population.shape[0]
        r = rng.integers(0, self.size, size=n)
        m_cr = self.m_cr[r]
        terminal = np.isnan(m_cr)
        cr = np.where(terminal, 0.0, draw_cr(rng, np.where(terminal, 0.0, m_cr)))
        f = draw_f(rng, self.m_f[r])
        n_best = np.full(n, min(max(2, round(self.p * P)), P), dtype=np.intp)
        self.f, self.cr = f, cr
        return pbest_trials(rng, x, context, self.archive, f, cr, n_best)

    def tell(self, rng: np.random.Generator, outcome: Outcome) -> None:
        """Archive the replaced targets; update memory slot k from the successful trials."""
        n = outcome.children.shape[0]
        success = outcome.improved & outcome.survived
        self._archive(rng, outcome.population[outcome.lineage[success]])
        if not success.any():
            return
        delta = improvement(outcome)[success]
        self.m_cr[self.k], self.m_f[self.k] = self.slot_update(
            self.f[:n][success], self.cr[:n][success], delta
        )
        self.k = (self.k + 1) % self.size

    def slot_update(self, f: Floats, cr: Floats, delta: Floats) -> tuple[float, float]:
        """New (M_CR[k], M_F[k]) from the successful trials' F, CR and |delta f|, each (s,):
        Lehmer means, terminal CR (see :func:`memory_update`)."""
        return memory_update(f, cr, delta, float(self.m_cr[self.k]))

    def _archive(self, rng: np.random.Generator, replaced: Floats) -> None:
        self.archive = np.concatenate([self.archive, replaced])
        extra = self.archive.shape[0] - self.capacity
        if extra > 0:
            keep = np.sort(rng.choice(self.archive.shape[0], size=self.capacity, replace=False))
            self.archive = self.archive[keep]


OPERATORS = (
    CrossoverOperator(
        name="lshade",
        settings_model=LSHADESettings,
        encodings=REAL_ENCODING,
        factory=LSHADE,
        n_parents=1,
        n_children=1,
        description="L-SHADE's adaptation (fixed population): DE current-to-pbest/1/bin",
    ),
)

__all__ = [
    "LSHADE",
    "OPERATORS",
    "LSHADESettings",
    "donors",
    "draw_cr",
    "draw_f",
    "improvement",
    "lehmer_mean",
    "memory_update",
    "pbest_trials",
    "weights",
]
