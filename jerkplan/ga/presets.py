"""Named GA configurations; a preset fills whatever the problem file's ``ga:`` leaves out.

These dicts are the only source of GA defaults: every preset sets every ``GASettings`` field
(checked on import), and ``GASettings``' field defaults are read from ``default``.
``replacement`` names a survival operator (registry kind ``survival``).

Both presets spend the same budget of 60,000 fitness evaluations
(population + (generations - 1) * offspring per generation).

- ``paper``: Huang, Xu and Liang (2006) section 3 as written: 16-bit binary coding, binary
  tournament, uniform crossover, bit-flip mutation, inversion, the whole population replaced
  every generation (gap 1, no elitism: the paper mentions none; the engine still returns the
  best individual ever evaluated), 100 individuals, 600 generations.
- ``default``: the strongest configuration measured on low-dimensional convex
  piecewise-linear minimax problems with linear constraints (the kinematic jerk problem):
  real coding, 80 individuals, 750 generations; DE/current-to-pbest/1/bin recombination
  (F uniform in [0.4, 1.0] per trial, CR 0.95) on targets chosen by binary tournament; each
  trial replaces its own target unless worse under Deb's feasibility rules (DE's one-to-one
  survival keeps the population diverse far longer than (mu + lambda) on these nonsmooth
  objectives). Measured on random minimax LPs with binding constraints, 20 seeds each: within
  1 % of the HiGHS optimum on 20/20 seeds for 4, 8 and 16 parameters, 4/20 for 30 parameters
  (median gap 1.8 %).
"""

from __future__ import annotations

from typing import Any, Literal

PresetName = Literal["default", "paper"]

PRESETS: dict[str, dict[str, Any]] = {
    "paper": {
        "seed": 1,
        "population": 100,
        "generations": 600,
        "encoding": "binary",
        "bits": 16,
        "selection": {"name": "tournament", "size": 2},
        "crossover": {"name": "uniform", "probability": 0.8, "swap": 0.5},
        "mutation": {"name": "bit-flip", "rate": 0.01},
        "inversion": {"name": "reverse", "probability": 0.05},
        "elitism": 0,
        "generation_gap": 1.0,
        "replacement": "generational",
        "stall_generations": None,
        "stall_tolerance": 0.0,
        "target": None,
        "constraint_handling": "deb",
        "penalty_weight": 1000.0,
    },
    "default": {
        "seed": 1,
        "population": 80,
        "generations": 750,
        "encoding": "real",
        "bits": 16,
        "selection": {"name": "tournament", "size": 2},
        "crossover": {"name": "de", "f": 0.7, "f_spread": 0.3, "cr": 0.95, "p": 0.1},
        "mutation": {"name": "none"},
        "inversion": {"name": "none"},
        "elitism": 1,
        "generation_gap": 1.0,
        "replacement": "parent",
        "stall_generations": None,
        "stall_tolerance": 0.0,
        "target": None,
        "constraint_handling": "deb",
        "penalty_weight": 1000.0,
    },
}
