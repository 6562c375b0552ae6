"""Inversion: reverse the genes between two random positions of a genome (the paper's operator)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydantic import Field

from jerkplan.ga.operators.base import (
    ALL_ENCODINGS,
    Context,
    Genome,
    InversionOperator,
    NoSettings,
    OperatorSettings,
    identity,
)


class InversionSettings(OperatorSettings):
    """probability: chance that a genome is inverted."""

    probability: float = Field(0.1, ge=0.0, le=1.0, description="per-genome inversion probability")


def reverse_segment(
    rng: np.random.Generator, genomes: Genome, context: Context, settings: InversionSettings
) -> Genome:
    """Reverse genes i..j (inclusive, i <= j uniform) of each selected genome. (n, L).

    Vectorised: position k of an inverted genome reads gene i + j - k when i <= k <= j.
    """
    n, L = genomes.shape
    chosen: NDArray[np.bool_] = rng.random(int(n)) < settings.probability
    ends = np.sort(rng.integers(0, L, size=(n, 2)), axis=1)
    i, j = ends[:, :1], ends[:, 1:]
    k = np.arange(L)[None, :]
    inside = (k >= i) & (k <= j) & chosen[:, None]
    src = np.where(inside, i + j - k, k)
    return np.take_along_axis(genomes, src, axis=1)


OPERATORS = (
    InversionOperator(
        name="reverse",
        settings_model=InversionSettings,
        encodings=ALL_ENCODINGS,
        function=reverse_segment,
        description="reverse a random segment",
    ),
    InversionOperator(
        name="none",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=identity,
        description="no inversion",
    ),
)
