"""SHADE: success-history based parameter adaptation for DE (Tanabe and Fukunaga 2013).

A stateful crossover (``crossover: shade``), one instance per run, meant for
``selection: permutation`` (every individual is a target once), ``replacement: parent``
(a trial replaces its target unless worse) and ``generation_gap: 1``; that combination is
SHADE as published (CEC 2013). The default preset does not use it.

Per target x_i (all vectors in the unit box):

- r_i uniform in {0..H-1}; CR_i ~ Normal(M_CR[r_i], 0.1) clipped to [0, 1];
  F_i ~ Cauchy(M_F[r_i], 0.1), drawn again while F_i <= 0, set to 1 if F_i > 1;
- p_i uniform in [2/P, p_max]; x_pbest uniform among the best max(2, round(p_i P));
- v = x_i + F_i (x_pbest - x_i) + F_i (x_r1 - x_r2), r1 from the population and r2 from
  the population joined with the archive A, r1, r2 and i distinct (current-to-pbest/1);
  a gene pushed below 0 (above 1) is set halfway between x_i and that bound;
- binomial crossover at rate CR_i with one forced gene j_rand.

After survival (``tell``) a trial is *successful* when it survived and is strictly better
than its target under the run's constraint handling. Its improvement |delta f| is
f(target) - f(trial) when both have the same total violation (under Deb's rules, both
feasible or equally infeasible), and the violation decrease when the trial wins on violation
(Deb's rules: a smaller total violation wins whatever the objective); under the static
penalty it is the decrease of the penalised objective. (An infinite improvement, from a
target whose fitness was NaN or inf, takes all the weight, shared equally among such
trials.) The targets replaced by successful trials join the archive; past ``archive * P``
members, random ones are dropped. If any trial succeeded, memory slot k becomes

    M_CR[k] = sum w_j CR_j,    M_F[k] = sum w_j F_j^2 / sum w_j F_j,
    w_j = |delta f_j| / sum |delta f|,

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


class SHADE:
    """One run's SHADE: memories ``m_f``, ``m_cr`` (H,), slot ``k``, ``archive`` (a, L)."""

    def __init__(self, run: RunInfo, settings: SHADESettings) -> None:
        self.size = settings.memory or run.population
        self.m_f: Floats = np.full(self.size, settings.initial_f)
        self.m_cr: Floats = np.full(self.size, settings.initial_cr)
        self.k = 0
        self.archive: Floats = np.empty((0, run.length))
        self.capacity = round(settings.archive * run.population)
        self.p_max = settings.p_max
        self.f: Floats = np.empty(0)  # the last generation's F and CR per trial
        self.cr: Floats = np.empty(0)

    name = "shade"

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
        cr = draw_cr(rng, self.m_cr[r])
        f = draw_f(rng, self.m_f[r])
        p_min = 2.0 / P
        p = rng.uniform(p_min, max(self.p_max, p_min), size=n)
        n_best = np.clip(np.rint(p * P).astype(np.intp), min(2, P), P)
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
        """New (M_CR[k], M_F[k]) from the successful trials' F, CR and |delta f|, each (s,)."""
        return memory_update(f, cr, delta)

    def _archive(self, rng: np.random.Generator, replaced: Floats) -> None:
        self.archive = np.concatenate([self.archive, replaced])
        extra = self.archive.shape[0] - self.capacity
        if extra > 0:
            keep = np.sort(rng.choice(self.archive.shape[0], size=self.capacity, replace=False))
            self.archive = self.archive[keep]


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


def memory_update(f: Floats, cr: Floats, delta: Floats) -> tuple[float, float]:
    """(weighted arithmetic mean of CR, weighted Lehmer mean of F), weights ~ delta. (s,) in."""
    inf = np.isinf(delta)
    w = inf.astype(np.float64) if inf.any() else np.asarray(delta, dtype=np.float64)
    w = w / w.sum()
    return float(np.sum(w * cr)), float(np.sum(w * f * f) / np.sum(w * f))


OPERATORS = (
    CrossoverOperator(
        name="shade",
        settings_model=SHADESettings,
        encodings=REAL_ENCODING,
        factory=SHADE,
        n_parents=1,
        n_children=1,
        description="SHADE: DE current-to-pbest/1/bin with success-history adaptation",
    ),
)

__all__ = [
    "OPERATORS",
    "SHADE",
    "SHADESettings",
    "donors",
    "draw_cr",
    "draw_f",
    "improvement",
    "memory_update",
    "pbest_trials",
]
