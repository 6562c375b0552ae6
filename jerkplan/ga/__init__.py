"""The GA core: a robot-agnostic genetic algorithm over a box with normalised constraints.

Public API: :func:`run_ga`, :class:`GASettings`, the result types, and the operator
registry (:mod:`jerkplan.ga.registry`). Operators (selection, crossover, mutation, inversion,
survival), stateless or created per run, follow the contract in
:mod:`jerkplan.ga.operators.base`; docs/operators.md shows how to write and publish one.
"""

from jerkplan.ga.encoding import Encoding
from jerkplan.ga.engine import run_ga
from jerkplan.ga.presets import PRESETS
from jerkplan.ga.settings import GASettings, OperatorChoice, parse_ga_settings
from jerkplan.ga.types import Evaluation, FitnessFunction, GAResult, GenerationStats, History

__all__ = [
    "PRESETS",
    "Encoding",
    "Evaluation",
    "FitnessFunction",
    "GAResult",
    "GASettings",
    "GenerationStats",
    "History",
    "OperatorChoice",
    "parse_ga_settings",
    "run_ga",
]
