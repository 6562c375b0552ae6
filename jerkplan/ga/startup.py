"""What every GA run does before its first generation, for the single- and multi-objective engines.

One place builds the run's `RunInfo`, starts the five operator instances from the settings and
draws the initial genomes (random, with the caller's individuals placed first), so the two
engines cannot drift apart on how a run begins.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jerkplan.ga import registry
from jerkplan.ga.encoding import Encoding, Genome
from jerkplan.ga.operators.base import Instance, RunInfo
from jerkplan.ga.settings import GASettings


@dataclass(frozen=True)
class RunStart:
    """A run's description, its started operators and its initial genomes.

    matings: crossover calls per generation, enough for ``settings.offspring`` children.
    genomes: the initial population, shape (population, encoding.length).
    select_needs_front: the selection operator takes a front record (``needs_front``).
    """

    run: RunInfo
    matings: int
    select: Instance
    cross: Instance
    mutate: Instance
    invert: Instance
    survive: Instance
    genomes: Genome
    select_needs_front: bool = False

    @property
    def instances(self) -> tuple[Instance, ...]:
        """The five operator instances, in the order they act."""
        return (self.select, self.cross, self.mutate, self.invert, self.survive)


def start_run(
    settings: GASettings,
    encoding: Encoding,
    rng: np.random.Generator,
    seed: int,
    initial: NDArray[np.float64] | None,
) -> RunStart:
    """Start the operators of ``settings`` for one run and draw its initial population.

    initial: shape (k, D), k <= population, placed first (clipped to the box; binary codings
        round them to the nearest level). ValueError on any other shape.
    """
    P = settings.population
    cx_op = registry.crossover_op(settings.crossover.name)
    run = RunInfo(
        seed=seed,
        population=P,
        offspring=settings.offspring,
        generations=settings.generations,
        encoding=settings.encoding,
        length=encoding.length,
        dims=encoding.dims,
        constraint_handling=settings.constraint_handling,
        penalty_weight=settings.penalty_weight,
        elitism=settings.elitism,
    )
    select_op = registry.selection_op(settings.selection.name)
    select = select_op.start(run, settings.selection.settings)
    cross = cx_op.start(run, settings.crossover.settings)
    mutate = registry.mutation_op(settings.mutation.name).start(run, settings.mutation.settings)
    invert = registry.inversion_op(settings.inversion.name).start(run, settings.inversion.settings)
    survive = registry.survival_op(settings.replacement.name).start(
        run, settings.replacement.settings
    )
    genomes = encoding.random(rng, P)
    if initial is not None:
        init = np.atleast_2d(np.asarray(initial, dtype=np.float64))
        if init.ndim != 2 or init.shape[1] != encoding.dims or init.shape[0] > P:
            raise ValueError(
                f"initial has shape {init.shape}, expected (k, {encoding.dims}) with k <= {P}"
            )
        genomes[: init.shape[0]] = encoding.encode(init)
    matings = -(-settings.offspring // cx_op.n_children)
    return RunStart(
        run, matings, select, cross, mutate, invert, survive, genomes, select_op.needs_front
    )
