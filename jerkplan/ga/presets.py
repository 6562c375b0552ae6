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
- ``default``: real coding, 80 individuals, 750 generations; L-SHADE's success-history
  adaptation of DE/current-to-pbest/1/bin (``crossover: lshade``, Tanabe and Fukunaga 2014,
  on a fixed population: memory of 6, weighted Lehmer means, terminal CR, p 0.11, archive
  2.6 P), every individual a target once per generation (``selection: permutation``); each
  trial replaces its own target unless worse under Deb's feasibility rules (DE's one-to-one
  survival keeps the population diverse far longer than (mu + lambda) on these nonsmooth
  objectives). Chosen on bench_speed (docs/operators.md, "L-SHADE"): against the fixed-F
  DE it replaced (F uniform in [0.4, 1.0], CR 0.95, binary-tournament targets), it ends
  closer to the best known on the D = 24 and 28 spacecraft tasks. It stops early when the
  best has not improved by 1e-6 (relative) for 60 generations, or (``solve``) once within
  ``target_gap`` 1e-6 of the certified bound.
- ``nsga2``: Deb, Pratap, Agarwal and Meyarivan (2002) as published, for multi-objective
  problems: real coding, 100 individuals, binary crowded tournaments (front, then crowding)
  that read the fronts and crowding of parents and offspring together, as the paper's main
  loop assigns them before the cut, with the winners of consecutive tournaments mated, as in
  Deb's reference code (``crowded-tournament``), SBX (probability 0.9,
  eta 20, each variable with probability 0.5), polynomial mutation (probability 1/D, eta 20),
  NSGA-II survival of parents and offspring together; 600 generations (60,000 evaluations).
  A child equal to a member or to an earlier child is bred again (``eliminate_duplicates``,
  an engine mechanism, as pymoo's NSGA-II does by default), so no evaluation is spent twice.
- ``front``: the default for multi-objective problems: the same NSGA-II survival with
  DE/current-to-pbest/1/bin variation (``crossover: de``: F uniform in [0.4, 1.0], CR 0.95,
  pbest among the best half by front
  and crowding), 100 individuals, stopping when the front's hypervolume has grown by less
  than 1e-4 (relative) for 60 generations, or after 600.
- ``cma``: CMA-ES inside the engine (``crossover: cma``, Hansen 2016, Table 1's default
  strategy parameters with active CMA's negative weights): each generation's offspring are
  sampled from the search distribution, ranked by Deb's feasibility rules, and the
  distribution is updated from that ranking (initial step 0.15 of the box, from the best
  member of the initial population); real coding, ``generation_gap`` 1, so
  lambda (offspring per generation) is the population. The population is 50 and the run
  600 generations (30,000 evaluations); CMA-ES's own default lambda = 4 + 3 ln D (10 at
  D = 8) suits small problems, and on bench_speed's tasks about 2 D did best (16 at D = 8,
  48-56 at D = 24-28; docs/operators.md, "CMA-ES"), so set ``population`` to about 2 D.
  ``replacement: plus`` keeps the best 50 ever evaluated (with ``elitism`` 1 the incumbent
  is always kept); selection is unused (``permutation``: every member once). It stops when
  the best has not improved by 1e-6 (relative) for 6,000 evaluations (``stall_evaluations``:
  the ``default`` preset's 60 generations of 100; counted in generations, a small lambda
  would stop after a few hundred evaluations), or (``solve``) once within ``target_gap``
  1e-6 of the certified bound.
"""

from __future__ import annotations

from typing import Any, Literal

PresetName = Literal["default", "paper", "nsga2", "front", "cma"]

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
        "stall_evaluations": None,
        "stall_tolerance": 0.0,
        "target": None,
        "target_gap": None,
        "eliminate_duplicates": False,
        "constraint_handling": "deb",
        "penalty_weight": 1000.0,
    },
    "default": {
        "seed": 1,
        "population": 80,
        "generations": 750,
        "encoding": "real",
        "bits": 16,
        "selection": {"name": "permutation"},
        "crossover": {
            "name": "lshade",
            "memory": 6,
            "initial_f": 0.5,
            "initial_cr": 0.5,
            "p": 0.11,
            "archive": 2.6,
        },
        "mutation": {"name": "none"},
        "inversion": {"name": "none"},
        "elitism": 1,
        "generation_gap": 1.0,
        "replacement": "parent",
        "stall_generations": 60,
        "stall_evaluations": None,
        "stall_tolerance": 1e-6,
        "target": None,
        "target_gap": 1e-6,
        "eliminate_duplicates": False,
        "constraint_handling": "deb",
        "penalty_weight": 1000.0,
    },
    "nsga2": {
        "seed": 1,
        "population": 100,
        "generations": 600,
        "encoding": "real",
        "bits": 16,
        "selection": "crowded-tournament",
        "crossover": {"name": "sbx", "probability": 0.9, "eta": 20.0, "per_variable": 0.5},
        "mutation": {"name": "polynomial", "probability": None, "eta": 20.0, "eta_final": None},
        "inversion": {"name": "none"},
        "elitism": 0,
        "generation_gap": 1.0,
        "replacement": "nsga2",
        "stall_generations": None,
        "stall_evaluations": None,
        "stall_tolerance": 0.0,
        "target": None,
        "target_gap": None,
        "eliminate_duplicates": True,
        "constraint_handling": "deb",
        "penalty_weight": 1000.0,
    },
    "front": {
        "seed": 1,
        "population": 100,
        "generations": 600,
        "encoding": "real",
        "bits": 16,
        "selection": {"name": "tournament", "size": 2},
        "crossover": {"name": "de", "f": 0.7, "f_spread": 0.3, "cr": 0.95, "p": 0.5},
        "mutation": {"name": "none"},
        "inversion": {"name": "none"},
        "elitism": 0,
        "generation_gap": 1.0,
        "replacement": "nsga2",
        "stall_generations": 60,
        "stall_evaluations": None,
        "stall_tolerance": 1e-4,
        "target": None,
        "target_gap": None,
        "eliminate_duplicates": False,
        "constraint_handling": "deb",
        "penalty_weight": 1000.0,
    },
    "cma": {
        "seed": 1,
        "population": 50,
        "generations": 600,
        "encoding": "real",
        "bits": 16,
        "selection": {"name": "permutation"},
        "crossover": {"name": "cma", "sigma": 0.15, "tol_x": 1e-12, "max_condition": 1e14},
        "mutation": {"name": "none"},
        "inversion": {"name": "none"},
        "elitism": 1,
        "generation_gap": 1.0,
        "replacement": "plus",
        "stall_generations": None,
        "stall_evaluations": 6000,
        "stall_tolerance": 1e-6,
        "target": None,
        "target_gap": 1e-6,
        "eliminate_duplicates": False,
        "constraint_handling": "deb",
        "penalty_weight": 1000.0,
    },
}
