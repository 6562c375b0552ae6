"""What a local step may spend: a wall-clock deadline and a count of evaluations."""

from __future__ import annotations

import time
from dataclasses import dataclass


@dataclass(frozen=True)
class Budget:
    """Limits on a local search, checked before each of its iterations.

    Attributes:
        deadline: a ``time.perf_counter()`` value after which no iteration starts, or None.
        evaluations: trajectories (motion and dynamics) the call may compute, or None.
    """

    deadline: float | None = None
    evaluations: int | None = None

    def spent(self, used: int) -> bool:
        """Whether ``used`` evaluations or the clock have exhausted the budget."""
        return not self.allows(used, 1)

    def allows(self, used: int, cost: int) -> bool:
        """Whether a step of ``cost`` evaluations may start after ``used``: within the count
        and before the deadline."""
        if self.evaluations is not None and used + cost > self.evaluations:
            return False
        return self.deadline is None or time.perf_counter() < self.deadline


UNLIMITED = Budget()
