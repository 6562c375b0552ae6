"""Selection operators: pick parent indices from population ranks (0 = best).

Ranks already encode the constraint handling (Deb's feasibility rules or a static
penalty), so every scheme below compares individuals the same way.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import Field

from jerkplan.ga.operators.base import (
    ALL_ENCODINGS,
    NoSettings,
    OperatorSettings,
    SelectionOperator,
)


class TournamentSettings(OperatorSettings):
    """size: contestants per tournament, drawn with replacement (2 = binary tournament)."""

    size: int = Field(2, ge=1, le=64, description="contestants per tournament")


def tournament(
    rng: np.random.Generator, ranks: NDArray[np.intp], n: int, settings: TournamentSettings
) -> NDArray[np.intp]:
    """n winners of ``size``-way tournaments; the winner has the smallest rank. Shape (n,)."""
    contestants = rng.integers(0, ranks.shape[0], size=(n, settings.size))
    winner = np.argmin(ranks[contestants], axis=1)
    out: NDArray[np.intp] = contestants[np.arange(n), winner].astype(np.intp)
    return out


def permutation(
    rng: np.random.Generator, ranks: NDArray[np.intp], n: int, settings: NoSettings
) -> NDArray[np.intp]:
    """Every individual once in random order (repeated if n > P), as DE assigns targets. (n,)."""
    P = ranks.shape[0]
    reps = -(-n // P)
    return np.concatenate([rng.permutation(P) for _ in range(reps)])[:n].astype(np.intp)


OPERATORS: tuple[SelectionOperator[Any], ...] = (
    SelectionOperator(
        name="tournament",
        settings_model=TournamentSettings,
        encodings=ALL_ENCODINGS,
        function=tournament,
        description="k-way tournament on rank (Deb's rules by default)",
    ),
    SelectionOperator(
        name="permutation",
        settings_model=NoSettings,
        encodings=ALL_ENCODINGS,
        function=permutation,
        description="each individual once, in random order",
    ),
)
