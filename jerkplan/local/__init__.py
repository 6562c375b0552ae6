"""Local optimisation from a point: the polish that keeps every limit and never worsens.

- `polish(problem, x0, settings)`: sequential linear programming on the kinematic programme
  with the dynamic limits linearised in a trust region, then SLSQP and vertex hops.
"""

from jerkplan.local.outcome import PolishResult, PolishSettings, PolishStop
from jerkplan.local.slp import polish

__all__ = ["PolishResult", "PolishSettings", "PolishStop", "polish"]
