"""Selection: Baker's linear ranking, a stateless selection over the run's ranks."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydantic import Field

from jerkplan.ga.operators.base import ALL_ENCODINGS, OperatorSettings, SelectionOperator


class RankingSettings(OperatorSettings):
    """pressure: expected copies of the best individual under linear ranking, in [1, 2]."""

    pressure: float = Field(1.5, ge=1.0, le=2.0, description="selection pressure s")


def linear_ranking(
    rng: np.random.Generator, ranks: NDArray[np.intp], n: int, settings: RankingSettings
) -> NDArray[np.intp]:
    """Baker's linear ranking: P(rank r) = (s - 2 (s - 1) r / (P - 1)) / P. Shape (n,).

    ``ranks`` (P,) is a permutation of 0..P-1, 0 the best under the run's constraint handling.
    """
    P = ranks.shape[0]
    s = settings.pressure
    if P == 1:
        return np.zeros(n, dtype=np.intp)
    p = (s - 2.0 * (s - 1.0) * ranks.astype(np.float64) / (P - 1)) / P
    return rng.choice(P, size=n, p=p / p.sum()).astype(np.intp)


RANKING = SelectionOperator(
    name="ranking",
    settings_model=RankingSettings,
    encodings=ALL_ENCODINGS,
    function=linear_ranking,
    description="linear ranking (roulette wheel over ranks; example plug-in)",
)
