"""The GA core: a robot-agnostic genetic algorithm over a box with normalised constraints.

Public API: :func:`run_ga` (one loop for one objective or a Pareto front of several),
:class:`GASettings`, the result types, the stop rules (:mod:`jerkplan.ga.termination`) and
the operator registry (:mod:`jerkplan.ga.registry`). Operators (selection, crossover,
mutation, inversion, survival), stateless or created per run, follow the contract in
:mod:`jerkplan.ga.operators.base`; docs/operators.md shows how to write and publish one.
"""

from jerkplan.ga.encoding import Encoding
from jerkplan.ga.presets import PRESETS
from jerkplan.ga.search import run_ga
from jerkplan.ga.settings import GASettings, OperatorChoice, parse_ga_settings
from jerkplan.ga.types import (
    Evaluation,
    FitnessFunction,
    GenerationRecord,
    History,
    SearchResult,
)

__all__ = [
    "PRESETS",
    "Encoding",
    "Evaluation",
    "FitnessFunction",
    "GASettings",
    "GenerationRecord",
    "History",
    "OperatorChoice",
    "SearchResult",
    "parse_ga_settings",
    "run_ga",
]
