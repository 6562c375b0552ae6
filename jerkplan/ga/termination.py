"""When a GA run stops: stop criteria as objects, one list of them for every engine.

Each criterion reads the run's `Progress` before a generation is bred and says whether the
run ends there; `Termination` asks its criteria in order and names the first that fired
(the run's ``stop_reason``). Both engines, one objective or a front, use the same criteria:
a criterion that has no meaning for a front (`Target`, a scalar objective's target) is
refused when the termination is built, not ignored.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from jerkplan.ga.settings import GASettings
from jerkplan.ga.types import StopReason


@dataclass(frozen=True)
class Progress:
    """Where a run stands before it breeds its next generation.

    Attributes:
        generation: generations run so far (the initial population is generation 1).
        evaluations: fitness evaluations so far.
        next_cost: the evaluations the next generation would take.
        stalled_generations: generations in a row without a significant improvement (of the
            best individual, or of a front's hypervolume).
        stalled_evaluations: evaluations since the last significant improvement.
        best_objective: the best individual's objective when it is feasible, else None
            (always None for a front).
    """

    generation: int
    evaluations: int
    next_cost: int
    stalled_generations: int
    stalled_evaluations: int
    best_objective: float | None = None


class Criterion(Protocol):
    """A stop rule: ``reason`` is what result.json calls it when it ends the run."""

    @property
    def reason(self) -> StopReason: ...

    def reached(self, progress: Progress) -> bool:
        """Whether the run ends before breeding another generation."""
        ...


@dataclass(frozen=True)
class Target:
    """A feasible best at or below ``value`` (one objective only)."""

    value: float
    reason: StopReason = "target"

    def reached(self, progress: Progress) -> bool:
        return progress.best_objective is not None and progress.best_objective <= self.value


@dataclass(frozen=True)
class ProvenGap:
    """Every ``every`` generations, ask ``proven`` (a branch and bound resumed against the
    best feasible objective, `jerkplan.planning.proving`) whether the gap between the
    incumbent and a proven lower bound is within its tolerance."""

    proven: Callable[[Progress], bool]
    every: int
    reason: StopReason = "proven-gap"

    def reached(self, progress: Progress) -> bool:
        return progress.generation % self.every == 0 and self.proven(progress)


@dataclass(frozen=True)
class Stall:
    """No significant improvement for ``generations`` generations or ``evaluations``
    evaluations, whichever is set and reached first (``stall_tolerance`` says what is
    significant)."""

    generations: int | None
    evaluations: int | None
    reason: StopReason = "stall"

    def reached(self, progress: Progress) -> bool:
        return (
            self.generations is not None and progress.stalled_generations >= self.generations
        ) or (self.evaluations is not None and progress.stalled_evaluations >= self.evaluations)


@dataclass(frozen=True)
class HypervolumeStall(Stall):
    """A front's `Stall`: its hypervolume (against the run's fixed reference point) has not
    grown significantly for ``generations`` generations or ``evaluations`` evaluations."""

    reason: StopReason = "hypervolume-stall"


@dataclass(frozen=True)
class Generations:
    """``limit`` generations run, the initial population included."""

    limit: int
    reason: StopReason = "generations"

    def reached(self, progress: Progress) -> bool:
        return progress.generation >= self.limit


@dataclass(frozen=True)
class Evaluations:
    """No generation starts that would take the run past ``limit`` evaluations (the initial
    population is always evaluated)."""

    limit: int
    reason: StopReason = "max-evaluations"

    def reached(self, progress: Progress) -> bool:
        return progress.evaluations + progress.next_cost > self.limit


@dataclass(frozen=True)
class Deadline:
    """No generation starts after ``at``, a ``time.perf_counter()`` value (the one rule whose
    result depends on the machine)."""

    at: float
    reason: StopReason = "time-limit"

    def reached(self, progress: Progress) -> bool:
        return time.perf_counter() >= self.at


@dataclass(frozen=True)
class Termination:
    """Stop criteria, asked in order; the first that is reached ends the run."""

    criteria: tuple[Criterion, ...]

    def reason(self, progress: Progress) -> StopReason | None:
        """The first criterion's reason that ``progress`` reaches, or None to go on."""
        for criterion in self.criteria:
            if criterion.reached(progress):
                return criterion.reason
        return None

    @classmethod
    def of(
        cls,
        settings: GASettings,
        *,
        objectives: int,
        deadline: float | None = None,
        max_evaluations: int | None = None,
    ) -> Termination:
        """The criteria of a run of ``settings`` with ``objectives`` objectives, in the order
        they are asked: target, stall (one objective's best, or a front's hypervolume),
        generations, evaluations, deadline.

        Raises:
            ValueError: a criterion that has no meaning for this run (``target`` with
                several objectives: a front has no scalar objective to reach).
        """
        criteria: list[Criterion] = []
        if settings.target is not None:
            if objectives > 1:
                raise ValueError(
                    "ga.target: a front has no single objective to reach; leave it out"
                )
            criteria.append(Target(settings.target))
        stall = Stall if objectives == 1 else HypervolumeStall
        criteria.append(stall(settings.stall_generations, settings.stall_evaluations))
        criteria.append(Generations(settings.generations))
        if max_evaluations is not None:
            criteria.append(Evaluations(max_evaluations))
        if deadline is not None:
            criteria.append(Deadline(deadline))
        return cls(tuple(criteria))


def most_generations(settings: GASettings, max_evaluations: int | None = None) -> int:
    """The most generations a run of ``settings`` can take, its initial population included
    (a progress bar's end): ``settings.generations``, or fewer when an evaluation cap ends
    the run first. The stall rule and a deadline may end it sooner still."""
    if max_evaluations is None:
        return settings.generations
    after_first = max(max_evaluations - settings.population, 0) // max(settings.offspring, 1)
    return max(1, min(settings.generations, 1 + after_first))
