"""The limits of a problem: one contract per limit kind, consumed by every solver.

- `Limit`: one bounded quantity; its excess, normalised constraint, margin and violation over a
  batch of motions, its unit, and, where the quantity is affine in the knots, its LP rows.
- `LimitSet`: every limit of one problem with the motion sampler they need; the GA's
  fitness, the report's margins, the LP bound and the polish all read limits through it.
"""

from jerkplan.limits.contract import Limit, joint_scale
from jerkplan.limits.limit_set import (
    FEASIBILITY_TOLERANCE,
    LIMIT_KINDS,
    LimitSet,
    Linearisation,
    problem_limits,
)
from jerkplan.limits.motion import MotionSampler, SampledMotion

__all__ = [
    "FEASIBILITY_TOLERANCE",
    "LIMIT_KINDS",
    "Limit",
    "LimitSet",
    "Linearisation",
    "MotionSampler",
    "SampledMotion",
    "joint_scale",
    "problem_limits",
]
