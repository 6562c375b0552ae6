"""The limits of a problem: one contract per limit kind, consumed by every solver.

- `Limit`: one bounded quantity; its excess, normalised constraint, margin and violation over a
  batch of motions, its unit, and, where the quantity is affine in the knots, its LP rows.
- `LimitSet`: every limit of one problem with the motion sampler they need, judged by one
  rule; the GA's fitness, the report's margins, the LP bound and the polish all read limits
  through it.
- The rules (`jerkplan.limits.rules`): `Screen` (the GA), `Certify` (feasibility: the polish,
  the certificate), `Report` (the report's worst instants), `Peaks` (peak objectives) and
  `Grid` (the samples only).
- `JudgementCache` and `LimitSetData`: what judgements keep between calls, owned by the
  caller (`jerkplan.limits.cache`).
"""

from jerkplan.limits.cache import JudgementCache, LimitSetData
from jerkplan.limits.contract import Limit, joint_scale
from jerkplan.limits.limit_set import (
    FEASIBILITY_TOLERANCE,
    LIMIT_KINDS,
    LimitSet,
    Linearisation,
    problem_limits,
)
from jerkplan.limits.motion import MotionSampler, SampledMotion
from jerkplan.limits.rules import Certify, Grid, Peaks, Report, Rule, Screen

__all__ = [
    "FEASIBILITY_TOLERANCE",
    "LIMIT_KINDS",
    "Certify",
    "Grid",
    "JudgementCache",
    "Limit",
    "LimitSet",
    "LimitSetData",
    "Linearisation",
    "MotionSampler",
    "Peaks",
    "Report",
    "Rule",
    "SampledMotion",
    "Screen",
    "joint_scale",
    "problem_limits",
]
