"""Contracts of the GA core: what a fitness function returns and what a run gives back.

The GA knows nothing about robots. It minimises an objective over a box, subject to
normalised constraint violations that the caller computes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

StopReason = Literal[
    "generations", "stall", "target", "time-limit", "max-evaluations", "interrupted"
]
"""Why a run stopped: its generations were run; ``stall_generations`` without a significant
improvement of the best; a feasible objective reached ``target``; the wall-clock deadline
passed; the next generation would exceed the evaluation budget; the user pressed Ctrl-C."""


@dataclass(frozen=True)
class Evaluation:
    """The fitness of a whole population.

    objective: shape (P,), minimised.
    violation: shape (P, K), >= 0, normalised violation per limit kind; 0 means met.
        K may be 0 (an unconstrained problem): pass ``np.zeros((P, 0))``.
    """

    objective: NDArray[np.float64]
    violation: NDArray[np.float64]


FitnessFunction = Callable[[NDArray[np.float64]], Evaluation]
"""Maps decision vectors X, shape (P, D), to an :class:`Evaluation`; one call per population."""


@dataclass(frozen=True)
class GenerationStats:
    """Summary of one generation, handed to ``on_generation`` and stored in the history.

    ``best_*`` describe the best individual of the current population under the run's
    constraint handling (Deb's rules or the static penalty).
    """

    generation: int  # 1 = the initial population
    evaluations: int  # cumulative fitness evaluations (individuals, not calls)
    best_objective: float
    best_violation: float  # total normalised violation of that individual
    mean_objective: float  # mean over the population (finite values only)
    feasible_fraction: float


@dataclass(frozen=True)
class History:
    """Per-generation arrays, each of shape (G,), G = generations run."""

    best_objective: NDArray[np.float64]
    mean_objective: NDArray[np.float64]
    best_violation: NDArray[np.float64]
    feasible_fraction: NDArray[np.float64]

    def as_dict(self) -> dict[str, list[float]]:
        """Plain lists, for result.json."""
        return {
            "best_objective": self.best_objective.tolist(),
            "mean_objective": self.mean_objective.tolist(),
            "best_violation": self.best_violation.tolist(),
            "feasible_fraction": self.feasible_fraction.tolist(),
        }


@dataclass(frozen=True)
class GAResult:
    """Outcome of :func:`jerkplan.ga.run_ga`.

    best_x: shape (D,), the best individual ever evaluated (Deb's rules, or the penalised
        objective under ``constraint_handling="penalty"``).
    best_violation: shape (K,), its per-kind violation.
    """

    best_x: NDArray[np.float64]
    best_objective: float
    best_violation: NDArray[np.float64]
    feasible: bool
    history: History
    evaluations: int
    generations_run: int
    stop_reason: StopReason
    seed: int

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (without the history)."""
        return {
            "best_x": self.best_x.tolist(),
            "best_objective": self.best_objective,
            "best_violation": self.best_violation.tolist(),
            "feasible": self.feasible,
            "evaluations": self.evaluations,
            "generations_run": self.generations_run,
            "stop_reason": self.stop_reason,
            "seed": self.seed,
        }
