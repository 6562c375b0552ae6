"""What the judgements of a problem's motions keep, owned by the caller (the model's data).

A `jerkplan.limits.LimitSet` and its `jerkplan.limits.rules.Rule` are immutable (the model);
what a judgement keeps for later ones is data that the caller creates and holds, as
crocoddyl's ``model.createData()`` or Pinocchio's ``Data``:

- `JudgementCache`: judgements that are a function of the problem, the rule, the sampler's
  configuration and the knots alone (a single trajectory judged from a cold start, and its
  grid motion), so that every set of the problem may read them: the judgements of one run
  (the certificate, the polish's start, the infeasibility list, the report) read one
  computation instead of repeating it. One run holds one and hands it to each step.
- `LimitSetData`: one set's work state between its calls (the last motion, the peaks of the
  last trajectory for a warm start, the peaks of a few recent ones for `LimitSet.linearise`,
  the dynamics' work arrays); these make a judgement depend on what the set judged before,
  so they are never shared between sets, nor between threads. The GA's fitness and the
  polish each hold one for their whole run.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Hashable, Mapping
from dataclasses import dataclass, field

from jerkplan.limits.intervals import IntervalPeaks
from jerkplan.limits.motion import SampledMotion
from jerkplan.limits.peaks import WarmStart
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.robot.batch import DynamicsWorkspace

JUDGEMENTS_KEPT = 4
"""Motions of this many single trajectories, judged from a cold start, a `JudgementCache`
keeps (and as many grid motions)."""


class JudgementCache:
    """The last cold judgements of one problem's motions; least recently used dropped first.

    One per run (not thread-safe): the run's steps read it one after another.

    Args:
        problem: the problem whose motions it keeps (a set of another problem refuses it).
        capacity: most entries held.
    """

    def __init__(self, problem: Problem, capacity: int = 2 * JUDGEMENTS_KEPT) -> None:
        self.problem = problem
        self.capacity = capacity
        self._entries: OrderedDict[Hashable, SampledMotion] = OrderedDict()

    def get(self, key: Hashable) -> SampledMotion | None:
        """The motion stored under ``key`` (now the most recently used), or None."""
        motion = self._entries.get(key)
        if motion is not None:
            self._entries.move_to_end(key)
        return motion

    def put(self, key: Hashable, motion: SampledMotion) -> None:
        """Store ``motion`` under ``key``, dropping the least recently used beyond capacity."""
        self._entries[key] = motion
        self._entries.move_to_end(key)
        while len(self._entries) > self.capacity:
            self._entries.popitem(last=False)

    def __len__(self) -> int:
        return len(self._entries)


Recent = tuple[Mapping[str, IntervalPeaks], FloatArray | None]
"""One recent trajectory's located peaks and its attitude error estimate (S, Ns) or None."""


@dataclass
class LimitSetData:
    """One `LimitSet`'s work state between calls (`LimitSet.create_data`).

    Attributes:
        cache: the run's shared cold judgements, or None (nothing shared).
        last: the last single trajectory's knots (1, D) and motion, or None.
        warm: the peaks located for the last single trajectory (`WarmStart`), or None.
        recent: per recent trajectory (by its knots' bytes), its `Recent` entry.
        workspace: the batched dynamics' work arrays (`DynamicsWorkspace`).
    """

    cache: JudgementCache | None = None
    last: tuple[FloatArray, SampledMotion] | None = None
    warm: WarmStart | None = None
    recent: dict[bytes, Recent] = field(default_factory=dict)
    workspace: DynamicsWorkspace = field(default_factory=DynamicsWorkspace)
