"""Example jerkplan GA operators, installed through the ``jerkplan.operators`` entry points.

- ``arithmetic`` (crossover, stateless): whole arithmetic recombination.
- ``one-fifth`` (mutation, stateful): Gaussian mutation whose step follows Rechenberg's
  1/5th success rule, adapted once per generation from the children that beat their parent.
"""

from jerkplan_example_operators.operators import (
    ARITHMETIC,
    ONE_FIFTH,
    ArithmeticSettings,
    OneFifthMutation,
    OneFifthSettings,
    arithmetic,
)

__all__ = [
    "ARITHMETIC",
    "ONE_FIFTH",
    "ArithmeticSettings",
    "OneFifthMutation",
    "OneFifthSettings",
    "arithmetic",
]
