"""Crossovers, all stateless: parents (2, m, L) in, two children per mating (2, m, L) out.

``one-point`` and ``two-point`` exchange whole genes and so accept every encoding;
``arithmetic`` and ``blend`` (BLX-alpha) mix values and accept the real encoding only, whose
genomes lie in the unit box.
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


class CrossoverSettings(OperatorSettings):
    """probability: chance a mating is crossed (else both children copy their parents)."""

    probability: float = Field(0.9, ge=0.0, le=1.0, description="crossover probability per mating")


def _crossed(rng: np.random.Generator, m: int, probability: float) -> NDArray[np.bool_]:
    """Shape (m,): whether each mating is crossed."""
    out: NDArray[np.bool_] = rng.random(int(m)) < probability
    return out


def _swap(parents: Genome, mask: NDArray[np.bool_]) -> Genome:
    """Children (2, m, L): child 0 takes parent 1's gene where mask (m, L), child 1 the reverse."""
    a, b = parents[0], parents[1]
    return np.stack([np.where(mask, b, a), np.where(mask, a, b)]).astype(parents.dtype, copy=False)


def arithmetic(
    rng: np.random.Generator, parents: Genome, context: Context, settings: CrossoverSettings
) -> Genome:
    """Children l a + (1 - l) b and (1 - l) a + l b, l ~ U(0, 1) per mating. (2, m, L)."""
    a, b = parents[0], parents[1]
    m = a.shape[0]
    lam = np.where(rng.random(m) < settings.probability, rng.random(m), 1.0)[:, None]
    return np.stack([lam * a + (1.0 - lam) * b, (1.0 - lam) * a + lam * b])


def one_point(
    rng: np.random.Generator, parents: Genome, context: Context, settings: CrossoverSettings
) -> Genome:
    """Swap the tails after one cut in 1..L-1. (2, m, L)."""
    _, m, L = parents.shape
    crossed = _crossed(rng, m, settings.probability)
    cut = rng.integers(1, max(L, 2), size=(m,))
    mask = (np.arange(L)[None, :] >= cut[:, None]) & crossed[:, None]
    return _swap(parents, mask)


def two_point(
    rng: np.random.Generator, parents: Genome, context: Context, settings: CrossoverSettings
) -> Genome:
    """Swap the genes between two cuts i <= j in 0..L. (2, m, L)."""
    _, m, L = parents.shape
    crossed = _crossed(rng, m, settings.probability)
    cuts = np.sort(rng.integers(0, L + 1, size=(m, 2)), axis=1)
    pos = np.arange(L)[None, :]
    mask = (pos >= cuts[:, :1]) & (pos < cuts[:, 1:]) & crossed[:, None]
    return _swap(parents, mask)


class BlendSettings(CrossoverSettings):
    """BLX-alpha: each gene uniform on the parents' interval widened by alpha on each side."""

    alpha: float = Field(0.5, ge=0.0, le=2.0, description="widening of the parents' interval")


def blend(
    rng: np.random.Generator, parents: Genome, context: Context, settings: BlendSettings
) -> Genome:
    """BLX-alpha on [0, 1] genomes, children clipped to the box. (2, m, L)."""
    a, b = parents[0], parents[1]
    _, m, L = parents.shape
    lo, d = np.minimum(a, b), np.abs(a - b)
    crossed = _crossed(rng, m, settings.probability)[:, None]
    u = rng.random((2, m, L))
    kids = np.clip(lo - settings.alpha * d + u * (1.0 + 2.0 * settings.alpha) * d, 0.0, 1.0)
    return np.where(crossed, kids, parents)


ARITHMETIC = CrossoverOperator(
    name="arithmetic",
    settings_model=CrossoverSettings,
    encodings=REAL_ENCODING,
    function=arithmetic,
    description="whole arithmetic recombination (example plug-in)",
)
ONE_POINT = CrossoverOperator(
    name="one-point",
    settings_model=CrossoverSettings,
    encodings=ALL_ENCODINGS,
    function=one_point,
    description="one-point crossover (example plug-in)",
)
TWO_POINT = CrossoverOperator(
    name="two-point",
    settings_model=CrossoverSettings,
    encodings=ALL_ENCODINGS,
    function=two_point,
    description="two-point crossover (example plug-in)",
)
BLEND = CrossoverOperator(
    name="blend",
    settings_model=BlendSettings,
    encodings=REAL_ENCODING,
    function=blend,
    description="blend crossover BLX-alpha (example plug-in)",
)
