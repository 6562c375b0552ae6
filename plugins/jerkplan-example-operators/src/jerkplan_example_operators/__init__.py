"""Example jerkplan GA operators, installed through the ``jerkplan.operators`` entry points.

A plug-in shows the operator API (:mod:`jerkplan.ga.operators.base`) at work, and holds the
textbook operators that no preset of jerkplan uses (they were built in up to jerkplan 0.2):

- selection ``ranking``: Baker's linear ranking;
- crossovers ``arithmetic`` (whole arithmetic recombination), ``one-point``, ``two-point``
  (any encoding) and ``blend`` (BLX-alpha), all stateless;
- mutations ``gaussian`` (stateless, optionally annealed) and ``one-fifth`` (stateful:
  Gaussian with Rechenberg's 1/5th success rule on its step).
"""

from jerkplan_example_operators.crossover import (
    ARITHMETIC,
    BLEND,
    ONE_POINT,
    TWO_POINT,
    BlendSettings,
    CrossoverSettings,
    arithmetic,
    blend,
    one_point,
    two_point,
)
from jerkplan_example_operators.mutation import (
    GAUSSIAN,
    ONE_FIFTH,
    GaussianSettings,
    OneFifthMutation,
    OneFifthSettings,
    gaussian,
)
from jerkplan_example_operators.selection import RANKING, RankingSettings, linear_ranking

__all__ = [
    "ARITHMETIC",
    "BLEND",
    "GAUSSIAN",
    "ONE_FIFTH",
    "ONE_POINT",
    "RANKING",
    "TWO_POINT",
    "BlendSettings",
    "CrossoverSettings",
    "GaussianSettings",
    "OneFifthMutation",
    "OneFifthSettings",
    "RankingSettings",
    "arithmetic",
    "blend",
    "gaussian",
    "linear_ranking",
    "one_point",
    "two_point",
]
