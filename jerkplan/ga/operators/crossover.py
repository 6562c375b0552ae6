"""Crossover (recombination) operators.

Two-parent operators take parents of shape (2, n, L) and return two children per mating,
shape (2, n, L). ``de`` is a one-parent (target) operator that reads donors from the
population in its :class:`Context` and returns one trial per target, shape (1, n, L).
Real-coded operators work in the unit box and keep children inside it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydantic import Field

from jerkplan.ga.operators.base import (
    ALL_ENCODINGS,
    REAL_ENCODING,
    Context,
    CrossoverOperator,
    Genome,
    OperatorSettings,
)


class UniformSettings(OperatorSettings):
    """probability: chance a mating is crossed; swap: per-gene chance to take the other parent."""

    probability: float = Field(0.9, ge=0.0, le=1.0, description="crossover probability per mating")
    swap: float = Field(0.5, ge=0.0, le=1.0, description="per-gene swap probability")


def _coin(rng: np.random.Generator, n: int, p: float) -> NDArray[np.bool_]:
    """Shape (n,): True with probability p."""
    out: NDArray[np.bool_] = rng.random(int(n)) < p
    return out


def _apply_mask(parents: Genome, mask: NDArray[np.bool_]) -> Genome:
    """Children (2, n, L): child 0 takes parent 1's gene where mask, child 1 the reverse."""
    a, b = parents[0], parents[1]
    return np.stack([np.where(mask, b, a), np.where(mask, a, b)]).astype(parents.dtype, copy=False)


def uniform(
    rng: np.random.Generator, parents: Genome, context: Context, settings: UniformSettings
) -> Genome:
    """Uniform crossover with a random template per mating (the paper's operator). (2, n, L)."""
    _, n, L = parents.shape
    crossed = _coin(rng, n, settings.probability)
    mask = (rng.random((n, L)) < settings.swap) & crossed[:, None]
    return _apply_mask(parents, mask)


class SBXSettings(OperatorSettings):
    """Simulated binary crossover (Deb and Agrawal 1995, bounded form).

    eta: distribution index, larger = children nearer their parents.
    """

    probability: float = Field(0.9, ge=0.0, le=1.0, description="crossover probability per mating")
    eta: float = Field(15.0, gt=0.0, le=1000.0, description="distribution index")
    per_variable: float = Field(0.5, ge=0.0, le=1.0, description="chance each gene is recombined")


def _sbx_betaq(
    u: NDArray[np.float64], beta: NDArray[np.float64], eta: float
) -> NDArray[np.float64]:
    alpha = 2.0 - np.power(beta, -(eta + 1.0))
    ua = u * alpha
    small = u <= 1.0 / alpha
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = np.power(np.where(small, ua, 1.0), 1.0 / (eta + 1.0))
        hi = np.power(1.0 / np.where(small, 1.0, 2.0 - ua), 1.0 / (eta + 1.0))
    return np.where(small, lo, hi)


def sbx(
    rng: np.random.Generator, parents: Genome, context: Context, settings: SBXSettings
) -> Genome:
    """Bounded SBX on [0, 1] genomes. (2, n, L)."""
    a, b = parents[0], parents[1]
    _, n, L = parents.shape
    y1, y2 = np.minimum(a, b), np.maximum(a, b)
    d = y2 - y1
    active = (
        _coin(rng, n, settings.probability)[:, None]
        & (rng.random((n, L)) < settings.per_variable)
        & (d > 1e-14)
    )
    dd = np.where(active, d, 1.0)
    u = rng.random((n, L))
    bq1 = _sbx_betaq(u, 1.0 + 2.0 * y1 / dd, settings.eta)
    bq2 = _sbx_betaq(u, 1.0 + 2.0 * (1.0 - y2) / dd, settings.eta)
    c1 = np.clip(0.5 * (y1 + y2 - bq1 * d), 0.0, 1.0)
    c2 = np.clip(0.5 * (y1 + y2 + bq2 * d), 0.0, 1.0)
    flip = rng.random((n, L)) < 0.5
    c1, c2 = np.where(flip, c2, c1), np.where(flip, c1, c2)
    return np.stack([np.where(active, c1, a), np.where(active, c2, b)])


class DESettings(OperatorSettings):
    """Differential evolution DE/current-to-pbest/1/bin (JADE's mutation, fixed parameters).

    trial = x + F (x_pbest - x) + F (x_r1 - x_r2), then binomial crossover with x at rate cr.
    x is the selected target; x_pbest a random one of the best ceil(p P); r1 != r2 uniform.
    F is drawn per target uniformly in [f - f_spread, f + f_spread] (dither). A gene pushed
    out of [0, 1] is set halfway between x and the bound it crossed.
    """

    f: float = Field(0.5, gt=0.0, le=2.0, description="differential weight F")
    f_spread: float = Field(0.0, ge=0.0, le=1.0, description="half-width of F's dither")
    cr: float = Field(0.9, ge=0.0, le=1.0, description="binomial crossover rate")
    p: float = Field(0.1, gt=0.0, le=1.0, description="fraction of the best used as pbest")


def de_current_to_pbest(
    rng: np.random.Generator, parents: Genome, context: Context, settings: DESettings
) -> Genome:
    """One DE trial per target, shape (1, n, L)."""
    x = parents[0]
    n, L = x.shape
    pop = context.population
    P = pop.shape[0]
    order = np.argsort(context.ranks, kind="stable")
    n_best = max(1, int(np.ceil(settings.p * P)))
    pbest = pop[order[rng.integers(0, n_best, size=n)]]
    r1 = rng.integers(0, P, size=n)
    r2 = rng.integers(0, max(P - 1, 1), size=n)
    r2 = np.where((r2 >= r1) & (P > 1), r2 + 1, r2)
    f = settings.f + settings.f_spread * (2.0 * rng.random(n) - 1.0)
    f = np.clip(f, 1e-3, 2.0)[:, None]
    v = x + f * (pbest - x) + f * (pop[r1] - pop[r2])
    v = np.where(v < 0.0, 0.5 * x, v)
    v = np.where(v > 1.0, 0.5 * (x + 1.0), v)
    take = rng.random((n, L)) < settings.cr
    take[np.arange(n), rng.integers(0, L, size=n)] = True
    out: Genome = np.where(take, v, x)[None, :, :]
    return out


OPERATORS = (
    CrossoverOperator(
        name="uniform",
        settings_model=UniformSettings,
        encodings=ALL_ENCODINGS,
        function=uniform,
        description="uniform crossover with a random template",
    ),
    CrossoverOperator(
        name="sbx",
        settings_model=SBXSettings,
        encodings=REAL_ENCODING,
        function=sbx,
        description="simulated binary crossover",
    ),
    CrossoverOperator(
        name="de",
        settings_model=DESettings,
        encodings=REAL_ENCODING,
        function=de_current_to_pbest,
        n_parents=1,
        n_children=1,
        description="differential evolution current-to-pbest/1/bin",
    ),
)
