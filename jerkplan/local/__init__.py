"""Local optimisation from a point: the polish that keeps every limit and never worsens.

- `polish(problem, x0, settings)`: sequential linear programming on the kinematic programme
  with the dynamic limits linearised in a trust region, then SLSQP and vertex hops; an
  infeasible ``x0`` is restored to feasibility first.
- `restore_feasibility(problem, x0, settings)`: from a point that breaks limits (the LP
  optimum, above all) to a nearby point that meets them all, by SLP on the violation.
"""

from jerkplan.local.budget import UNLIMITED, Budget
from jerkplan.local.outcome import PolishResult, PolishSettings, PolishStop
from jerkplan.local.restore import RestoreResult, RestoreSettings, restore_feasibility
from jerkplan.local.slp import polish

__all__ = [
    "UNLIMITED",
    "Budget",
    "PolishResult",
    "PolishSettings",
    "PolishStop",
    "RestoreResult",
    "RestoreSettings",
    "polish",
    "restore_feasibility",
]
