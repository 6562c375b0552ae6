"""Hand-made runs and generation outcomes for the adaptive operators' tests (SHADE, L-SHADE,
CMA): a real-coded run, and four members with their children and survivors."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga.operators.base import Outcome, RunInfo

POP = np.array([[0.1, 0.1], [0.2, 0.2], [0.3, 0.3], [0.4, 0.4]])
KIDS = np.array([[0.15, 0.1], [0.25, 0.2], [0.35, 0.3], [0.45, 0.4]])


def real_run(length: int = 2, population: int = 4) -> RunInfo:
    """A real-coded run of ``population`` members, as many offspring, ``length`` genes."""
    return RunInfo(
        seed=0,
        population=population,
        offspring=population,
        generations=10,
        encoding="real",
        length=length,
        dims=length,
    )


def outcome(
    obj: list[float],
    cv: list[float],
    child_obj: list[float],
    child_cv: list[float],
    survivors: list[int],
    kids: NDArray[np.float64] = KIDS,
) -> Outcome:
    return Outcome(
        generation=2,
        population=POP,
        objective=np.array(obj),
        violation=np.array(cv),
        parents=np.arange(4, dtype=np.intp)[None, :],
        lineage=np.arange(4, dtype=np.intp),
        children=kids,
        child_objective=np.array(child_obj),
        child_violation=np.array(child_cv),
        survivors=np.array(survivors, dtype=np.intp),
    )
