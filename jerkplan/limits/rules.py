"""The judging rules: how a `jerkplan.limits.LimitSet` judges a motion between its samples.

Limits hold in continuous time, not only at the samples (docs/method.md section 5). A rule is
a small immutable object that a caller constructs and hands to `LimitSet`; it says what a
judgement computes and builds it (`Rule.judge`). What a judgement keeps for the next one (the
last motion, the warm-start peaks, a memo of cold judgements) is data the caller owns
(`jerkplan.limits.cache`), never the rule's or the set's.

- `Screen` (the GA's, over a whole population): every limit by a bound from the samples
  alone, per segment the largest sample plus ``M2 h^2 / 8``
  (`jerkplan.limits.peaks.screen_bounds`), which costs little more than the samples and is
  not below the exact or located maximum, so a point the GA calls feasible is feasible for
  the polish too; the attitude carries its integration error estimate.
- `Certify` (the verdict on feasibility: the polish, the certificate): q, v, a and jerk by
  the exact extremes of their polynomials, read from rigorous sample bounds where those show
  the limit met; torque and base quantities per sample interval, located on the exact
  dynamics wherever the samples let the interval come near the bound; the attitude carries
  its integration error estimate, so that a point this rule calls feasible meets the
  report's error-controlled attitude.
- `Report` (what the report says): every exact extreme, and each limit's worst instant
  located, far from its bound too (its margin and where it is).
- `Peaks` (peak objectives, the reported front): every side's own maximum located
  (`jerkplan.limits.Limit.peak` exact for every side).
- `Grid`: at the grid samples only (what jerkplan did before; kept for comparisons).

The exact rules differ only in which intervals they search (`jerkplan.limits.peaks.PeakSearch`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import ClassVar, Protocol

from jerkplan.limits.cache import LimitSetData
from jerkplan.limits.contract import Limit
from jerkplan.limits.motion import Reader, SampledMotion
from jerkplan.limits.peaks import PeakSearch, screen_bounds
from jerkplan.problem.model import FloatArray, Problem


class Judged(Protocol):
    """What a rule reads of the set it judges for (`jerkplan.limits.LimitSet`)."""

    problem: Problem
    active: tuple[Limit, ...]
    dynamic: tuple[Limit, ...]
    affine: tuple[Limit, ...]

    def sampled(self, X: FloatArray, data: LimitSetData) -> SampledMotion:
        """The grid motion of ``X`` (P, D), with this set's sampler."""
        ...

    def located(self, X: FloatArray, data: LimitSetData) -> SampledMotion:
        """The motion of ``X`` with the dynamic limits' peaks located as the rule searches."""
        ...


@dataclass(frozen=True)
class Rule:
    """How motions are judged between their samples (module docstring).

    Class attributes:
        name: the rule's name, part of a judgement's key in a `JudgementCache`.
        exact: affine limits by their exact polynomial extremes, dynamic ones by peaks
            located on the exact dynamics.
        search: for an exact rule, which interval maxima are located (`PeakSearch`).
        between_samples: the limits hold between the samples (every rule but `Grid`).
        attitude_error: the attitude carries the grid integration's error estimate.
    """

    name: ClassVar[str]
    exact: ClassVar[bool] = False
    search: ClassVar[PeakSearch] = "every"
    between_samples: ClassVar[bool] = True
    attitude_error: ClassVar[bool] = False

    def judge(self, limits: Judged, X: FloatArray, data: LimitSetData) -> SampledMotion:
        """The motion of ``X`` (P, D) judged by this rule, from a cold or warm start."""
        return limits.sampled(X, data)

    def readers(self, limits: Judged) -> dict[str, Reader]:
        """How each set limit's excess is read from a motion this rule judged
        (`SampledMotion.readers`); a limit left out is read at the grid samples."""
        return {}


@dataclass(frozen=True)
class Grid(Rule):
    """Every limit at the grid samples only."""

    name: ClassVar[str] = "grid"
    between_samples: ClassVar[bool] = False


@dataclass(frozen=True)
class Screen(Rule):
    """The GA's screen: per segment the largest sample plus the curvature term."""

    name: ClassVar[str] = "screen"
    attitude_error: ClassVar[bool] = True

    def judge(self, limits: Judged, X: FloatArray, data: LimitSetData) -> SampledMotion:
        motion = limits.sampled(X, data)
        screened = tuple(limit for limit in limits.active if not limit.own_peaks)
        return replace(motion, peaks=screen_bounds(screened, motion, limits.problem.spline))

    def readers(self, limits: Judged) -> dict[str, Reader]:
        return {limit.kind: limit.interval_excess for limit in limits.active}


@dataclass(frozen=True)
class _Exact(Rule):
    """Exact extremes of the affine limits, located peaks of the dynamic ones."""

    name: ClassVar[str] = "exact"
    exact: ClassVar[bool] = True

    def judge(self, limits: Judged, X: FloatArray, data: LimitSetData) -> SampledMotion:
        if limits.dynamic:
            return limits.located(X, data)
        return limits.sampled(X, data)

    def readers(self, limits: Judged) -> dict[str, Reader]:
        readers = {limit.kind: self._affine(limit) for limit in limits.affine}
        return readers | {limit.kind: limit.interval_excess for limit in limits.dynamic}

    def _affine(self, limit: Limit) -> Reader:
        return limit.extreme_excess


@dataclass(frozen=True)
class Certify(_Exact):
    """Feasibility at every instant: peaks searched where they can come near a limit."""

    name: ClassVar[str] = "certify"
    search: ClassVar[PeakSearch] = "near"
    attitude_error: ClassVar[bool] = True

    def _affine(self, limit: Limit) -> Reader:
        # an affine limit no segment can reach is met by rigorous sample bounds, no roots
        return limit.covered_excess


@dataclass(frozen=True)
class Report(_Exact):
    """Every limit's worst instant located, far from its bound too."""

    name: ClassVar[str] = "report"
    search: ClassVar[PeakSearch] = "worst"


@dataclass(frozen=True)
class Peaks(_Exact):
    """Every side's own maximum located (peak objectives)."""

    name: ClassVar[str] = "peaks"
    search: ClassVar[PeakSearch] = "every"
