"""Contracts of the GA core: what a fitness function returns and what a run gives back.

The GA knows nothing about robots. It minimises one objective, or approximates the Pareto
front of several, over a box, subject to normalised constraint violations that the caller
computes.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

StopReason = Literal[
    "generations",
    "stall",
    "hypervolume-stall",
    "target",
    "proven-gap",
    "time-limit",
    "max-evaluations",
    "interrupted",
]
"""Why a run stopped: its generations were run; ``stall_generations`` without a significant
improvement of the best (one objective) or of the front's hypervolume (several); a feasible
objective reached
``target``; a branch and bound proved the best within its tolerance (``proven-gap``, a
solve's); the wall-clock deadline passed; the next generation would exceed the evaluation
budget; the user pressed Ctrl-C."""


@dataclass(frozen=True)
class Evaluation:
    """The fitness of a whole population.

    objectives: shape (P, M), every one minimised; shape (P,) for one objective.
    violation: shape (P, K), >= 0, normalised violation per limit kind; 0 means met.
        K may be 0 (an unconstrained problem): pass ``np.zeros((P, 0))``.
    """

    objectives: NDArray[np.float64]
    violation: NDArray[np.float64]

    @property
    def objective(self) -> NDArray[np.float64]:
        """The first objective, (P,)."""
        objectives = np.asarray(self.objectives)
        return objectives if objectives.ndim == 1 else objectives[:, 0]


FitnessFunction = Callable[[NDArray[np.float64]], Evaluation]
"""Maps decision vectors X, shape (P, D), to an :class:`Evaluation`; one call per population."""


@dataclass(frozen=True)
class GenerationRecord:
    """One generation, handed to ``on_generation`` and kept in the run's history.

    For one objective, ``best_*`` describe the population's best member under the run's
    constraint handling (Deb's rules or the static penalty) and ``mean_objective`` is the mean
    of the finite objectives; for a front, ``best_violation`` is the least total violation and
    ``hypervolume`` the feasible front's against that generation's reference point (0 while
    nothing is feasible). A float that does not apply (a front's best objective, one
    objective's hypervolume) is NaN. ``front_size``: the population's feasible non-dominated
    members (one objective: 1 once a member is feasible, else 0).
    """

    generation: int  # 1 = the initial population
    evaluations: int  # cumulative fitness evaluations (individuals, not calls)
    feasible_fraction: float
    best_violation: float  # total normalised violation
    front_size: int
    best_objective: float = float("nan")
    mean_objective: float = float("nan")
    hypervolume: float = float("nan")


@dataclass(frozen=True)
class History:
    """A run's generation records, iterable as records and readable as columns of shape (G,).

    G = generations run; a column is NaN where its field does not apply (see
    `GenerationRecord`).
    """

    records: tuple[GenerationRecord, ...]

    def __iter__(self) -> Iterator[GenerationRecord]:
        return iter(self.records)

    def __len__(self) -> int:
        return len(self.records)

    def __getitem__(self, generation: int) -> GenerationRecord:
        return self.records[generation]

    def _column(self, name: str) -> NDArray[np.float64]:
        return np.array([getattr(r, name) for r in self.records], dtype=np.float64)

    @property
    def evaluations(self) -> NDArray[np.float64]:
        return self._column("evaluations")

    @property
    def feasible_fraction(self) -> NDArray[np.float64]:
        return self._column("feasible_fraction")

    @property
    def best_violation(self) -> NDArray[np.float64]:
        return self._column("best_violation")

    @property
    def front_size(self) -> NDArray[np.float64]:
        return self._column("front_size")

    @property
    def best_objective(self) -> NDArray[np.float64]:
        return self._column("best_objective")

    @property
    def mean_objective(self) -> NDArray[np.float64]:
        return self._column("mean_objective")

    @property
    def hypervolume(self) -> NDArray[np.float64]:
        return self._column("hypervolume")


@dataclass(frozen=True)
class SearchResult:
    """Outcome of :func:`jerkplan.ga.run_ga`, for one objective or several.

    x: shape (F, D): one objective, F = 1, the best individual ever evaluated (Deb's rules,
        or the penalised objective under ``constraint_handling="penalty"``); several, the
        final population's feasible non-dominated points sorted by the first objective, or
        its one least-violating point when none is feasible.
    objectives: shape (F, M). violation: shape (F, K), per limit kind.
    feasible: whether ``x`` meets every constraint.
    reference: shape (M,), a front's last hypervolume reference point; None for one objective.
    """

    x: NDArray[np.float64]
    objectives: NDArray[np.float64]
    violation: NDArray[np.float64]
    feasible: bool
    history: History
    evaluations: int
    generations_run: int
    stop_reason: StopReason
    seed: int
    reference: NDArray[np.float64] | None = None

    @property
    def best_x(self) -> NDArray[np.float64]:
        """The first point, (D,): one objective's best individual."""
        first: NDArray[np.float64] = self.x[0]
        return first

    @property
    def best_objective(self) -> float:
        """The first point's first objective."""
        return float(self.objectives[0, 0])

    @property
    def best_violation(self) -> NDArray[np.float64]:
        """The first point's per-kind violation, (K,)."""
        first: NDArray[np.float64] = self.violation[0]
        return first
