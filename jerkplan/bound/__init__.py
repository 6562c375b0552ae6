"""Certified lower bounds from the kinematic convex programme.

- `kinematic_bound(problem)`: the exact optimum of the problem without its dynamic limits
  (LP, or QP for squared-integral), a lower bound of the problem as posed (search box
  included); `certified(problem, bound)` says whether it also meets the dynamic limits.
- `ConvexProgram`: that programme, which also takes extra rows and a box (the polish's).
"""

from jerkplan.bound.lp import KinematicBound, certified, kinematic_bound
from jerkplan.bound.program import ConvexProgram

__all__ = ["ConvexProgram", "KinematicBound", "certified", "kinematic_bound"]
