"""Certified lower bounds and local polish from the kinematic convex programme.

- `kinematic_bound(problem)`: the exact optimum of the problem without its dynamic limits
  (LP, or QP for squared-integral), a lower bound of the problem as posed (search box
  included); `certified(problem, bound)` says whether it also meets the dynamic limits.
- `polish(problem, x0)`: sequential linear programming from a feasible point, never worse.
"""

from jerkplan.bound.lp import KinematicBound, certified, kinematic_bound
from jerkplan.bound.polish import PolishResult, polish

__all__ = ["KinematicBound", "PolishResult", "certified", "kinematic_bound", "polish"]
