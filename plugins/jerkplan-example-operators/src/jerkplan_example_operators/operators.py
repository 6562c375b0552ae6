"""The two example operators: a pure function, and a class made afresh for every run."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydantic import Field

from jerkplan.ga.operators.base import (
    REAL_ENCODING,
    Context,
    CrossoverOperator,
    Genome,
    MutationOperator,
    OperatorSettings,
    Outcome,
    RunInfo,
)

# --- stateless: a pure function plus its declaration ------------------------------------


class ArithmeticSettings(OperatorSettings):
    """probability: chance a mating is crossed."""

    probability: float = Field(0.9, ge=0.0, le=1.0, description="crossover probability per mating")


def arithmetic(
    rng: np.random.Generator, parents: Genome, context: Context, settings: ArithmeticSettings
) -> Genome:
    """Children l a + (1 - l) b and (1 - l) a + l b, l ~ U(0, 1) per mating. (2, m, L)."""
    a, b = parents[0], parents[1]
    m = a.shape[0]
    lam = np.where(rng.random(m) < settings.probability, rng.random(m), 1.0)[:, None]
    return np.stack([lam * a + (1.0 - lam) * b, (1.0 - lam) * a + lam * b])


ARITHMETIC = CrossoverOperator(
    name="arithmetic",
    settings_model=ArithmeticSettings,
    encodings=REAL_ENCODING,
    function=arithmetic,
    description="whole arithmetic recombination (example plug-in)",
)

# --- stateful: a factory (here a class) called once per run -----------------------------


class OneFifthSettings(OperatorSettings):
    """Gaussian mutation with Rechenberg's 1/5th success rule on its step size.

    After each generation, with s the fraction of children strictly better than their own
    parent (the run's constraint handling): sigma /= factor if s > 1/5, sigma *= factor if
    s < 1/5, kept in [sigma_min, sigma_max].
    """

    sigma: float = Field(0.1, gt=0.0, le=1.0, description="initial step (fraction of range)")
    factor: float = Field(0.85, gt=0.0, lt=1.0, description="step multiplier on low success")
    probability: float | None = Field(
        None, ge=0.0, le=1.0, description="per-gene probability (None = 1/L)"
    )
    sigma_min: float = Field(1e-9, gt=0.0, description="smallest step")
    sigma_max: float = Field(0.5, gt=0.0, le=1.0, description="largest step")


class OneFifthMutation:
    """One run's 1/5th-rule mutation: ``sigma`` and ``history`` are its state."""

    def __init__(self, run: RunInfo, settings: OneFifthSettings) -> None:
        self.settings = settings
        self.rate = 1.0 / run.length if settings.probability is None else settings.probability
        self.sigma = settings.sigma
        self.history: list[float] = [self.sigma]  # sigma after each generation

    def __call__(self, rng: np.random.Generator, genomes: Genome, context: Context) -> Genome:
        """Add N(0, sigma^2) to selected genes, reflected into [0, 1]. (n, L) float64."""
        y = np.asarray(genomes, dtype=np.float64)
        hit = rng.random(y.shape) < self.rate
        step = self.sigma * rng.standard_normal(y.shape)
        m = np.mod(y + step, 2.0)
        out: NDArray[np.float64] = np.where(hit, np.where(m > 1.0, 2.0 - m, m), y)
        return out

    def tell(self, rng: np.random.Generator, outcome: Outcome) -> None:
        """Adapt sigma from the generation's success rate."""
        success = float(np.mean(outcome.improved)) if outcome.children.shape[0] else 0.2
        s = self.settings
        if success > 0.2:
            self.sigma /= s.factor
        elif success < 0.2:
            self.sigma *= s.factor
        self.sigma = min(max(self.sigma, s.sigma_min), s.sigma_max)
        self.history.append(self.sigma)


ONE_FIFTH = MutationOperator(
    name="one-fifth",
    settings_model=OneFifthSettings,
    encodings=REAL_ENCODING,
    factory=OneFifthMutation,
    description="Gaussian mutation, step by the 1/5th success rule (example plug-in)",
)
