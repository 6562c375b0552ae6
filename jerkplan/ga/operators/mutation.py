"""Mutation operators. Genomes (n, L) in, genomes (n, L) out, dtype kept.

Rates left at ``None`` default to 1/L, one changed gene per genome on average.
The real-coded mutation works in the unit box and keeps genes in [0, 1]; its distribution
index may be annealed linearly over the run (``eta_final``, reached at the last generation).
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from jerkplan.ga.operators.base import (
    ALL_ENCODINGS,
    BINARY_ENCODINGS,
    REAL_ENCODING,
    Context,
    Genome,
    MutationOperator,
    NoSettings,
    OperatorSettings,
    identity,
)


def _rate(rate: float | None, L: int) -> float:
    return 1.0 / max(L, 1) if rate is None else rate


def _annealed(start: float, final: float | None, progress: float) -> float:
    return start if final is None else start + (final - start) * progress


class BitFlipSettings(OperatorSettings):
    """rate: probability that each bit flips (None = 1/L)."""

    rate: float | None = Field(None, ge=0.0, le=1.0, description="per-bit flip probability")


def bit_flip(
    rng: np.random.Generator, genomes: Genome, context: Context, settings: BitFlipSettings
) -> Genome:
    """Flip each bit independently with probability ``rate``. (n, L) uint8."""
    flips = rng.random(genomes.shape) < _rate(settings.rate, genomes.shape[1])
    out: Genome = np.bitwise_xor(genomes, flips.astype(genomes.dtype))
    return out


class PolynomialSettings(OperatorSettings):
    """Deb's bounded polynomial mutation; eta: distribution index (larger = smaller steps)."""

    probability: float | None = Field(
        None, ge=0.0, le=1.0, description="per-gene probability (None = 1/L)"
    )
    eta: float = Field(20.0, gt=0.0, le=1000.0, description="distribution index at the start")
    eta_final: float | None = Field(
        None, gt=0.0, le=1000.0, description="distribution index at the end"
    )


def polynomial(
    rng: np.random.Generator, genomes: Genome, context: Context, settings: PolynomialSettings
) -> Genome:
    """Bounded polynomial mutation on [0, 1] genomes. (n, L) float64."""
    y = np.asarray(genomes, dtype=np.float64)
    eta = _annealed(settings.eta, settings.eta_final, context.progress)
    hit = rng.random(y.shape) < _rate(settings.probability, y.shape[1])
    r = rng.random(y.shape)
    power = 1.0 / (eta + 1.0)
    low = r < 0.5
    xy = np.where(low, y, 1.0 - y)  # room towards the bound on the side of the step
    val = np.where(
        low,
        2.0 * r + (1.0 - 2.0 * r) * np.power(1.0 - xy, eta + 1.0),
        2.0 * (1.0 - r) + 2.0 * (r - 0.5) * np.power(1.0 - xy, eta + 1.0),
    )
    dq = np.where(low, np.power(val, power) - 1.0, 1.0 - np.power(val, power))
    return np.where(hit, np.clip(y + dq, 0.0, 1.0), y)


OPERATORS = (
    MutationOperator(
        name="bit-flip",
        settings_model=BitFlipSettings,
        encodings=BINARY_ENCODINGS,
        function=bit_flip,
        description="independent bit flips",
    ),
    MutationOperator(
        name="polynomial",
        settings_model=PolynomialSettings,
        encodings=REAL_ENCODING,
        function=polynomial,
        description="bounded polynomial mutation",
    ),
    MutationOperator(
        name="none",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=identity,
        description="no mutation",
    ),
)
