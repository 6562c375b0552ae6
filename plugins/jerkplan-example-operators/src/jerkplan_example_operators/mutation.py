"""Gaussian mutations of real genomes in the unit box: a stateless one and a stateful one.

- ``gaussian`` (stateless, a pure function): a fixed step, or one annealed linearly over the
  run (``sigma_final``, reached at the last generation, read from ``context.progress``).
- ``one-fifth`` (stateful, a class made afresh for every run): the step follows Rechenberg's
  1/5th success rule, adapted once per generation in ``tell``.

Both change each gene with ``probability`` (None = 1/L) and fold the result back into [0, 1]
by reflection at the bounds.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydantic import Field

from jerkplan.ga.operators.base import (
    REAL_ENCODING,
    Context,
    Genome,
    MutationOperator,
    OperatorSettings,
    Outcome,
    RunInfo,
)


def reflect(y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Values folded into [0, 1] by reflection at the bounds, shape of y."""
    m = np.mod(y, 2.0)
    out: NDArray[np.float64] = np.where(m > 1.0, 2.0 - m, m)
    return out


def _step(
    rng: np.random.Generator, genomes: Genome, rate: float, sigma: float
) -> NDArray[np.float64]:
    """N(0, sigma^2) added to each gene with probability ``rate``, reflected. (n, L) float64."""
    y = np.asarray(genomes, dtype=np.float64)
    hit = rng.random(y.shape) < rate
    step = sigma * rng.standard_normal(y.shape)
    out: NDArray[np.float64] = np.where(hit, reflect(y + step), y)
    return out


# --- stateless: a pure function plus its declaration ------------------------------------


class GaussianSettings(OperatorSettings):
    """sigma: standard deviation as a fraction of each parameter's range."""

    probability: float | None = Field(
        None, ge=0.0, le=1.0, description="per-gene probability (None = 1/L)"
    )
    sigma: float = Field(0.1, gt=0.0, le=1.0, description="step at the start (fraction of range)")
    sigma_final: float | None = Field(None, gt=0.0, le=1.0, description="step at the end")


def gaussian(
    rng: np.random.Generator, genomes: Genome, context: Context, settings: GaussianSettings
) -> Genome:
    """Add N(0, sigma^2) to selected genes, reflected into [0, 1]. (n, L) float64."""
    L = genomes.shape[1]
    rate = 1.0 / max(L, 1) if settings.probability is None else settings.probability
    sigma = settings.sigma
    if settings.sigma_final is not None:
        sigma += (settings.sigma_final - settings.sigma) * context.progress
    return _step(rng, genomes, rate, sigma)


GAUSSIAN = MutationOperator(
    name="gaussian",
    settings_model=GaussianSettings,
    encodings=REAL_ENCODING,
    function=gaussian,
    description="Gaussian mutation, reflected at the bounds (example plug-in)",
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
        return _step(rng, genomes, self.rate, self.sigma)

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
