"""Operator contracts: a pure array function plus a thin, typed wrapper.

Every operator declares its kind, its name, the encodings it accepts and a pydantic model of
its settings (validated ranges, documented defaults). The wrapper checks the shape and dtype
of what a function returns, so a third-party plug-in cannot silently corrupt a population.

Genomes are arrays of shape (n, L): ``uint8`` 0/1 bits for the binary and Gray encodings,
``float64`` in [0, 1] for the real encoding (see :mod:`jerkplan.ga.encoding`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, Generic, Literal, TypeVar

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict

from jerkplan.ga.encoding import ENCODINGS, EncodingName

OperatorKind = Literal["selection", "crossover", "mutation", "inversion"]
OPERATOR_KINDS: tuple[OperatorKind, ...] = ("selection", "crossover", "mutation", "inversion")
ALL_ENCODINGS: frozenset[EncodingName] = frozenset(ENCODINGS)
BINARY_ENCODINGS: frozenset[EncodingName] = frozenset({"binary", "gray"})
REAL_ENCODING: frozenset[EncodingName] = frozenset({"real"})

Genome = NDArray[Any]


class OperatorSettings(BaseModel):
    """Base of every operator's settings model: strict, immutable, no unknown keys."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class NoSettings(OperatorSettings):
    """For operators without parameters."""


S = TypeVar("S", bound=OperatorSettings)


@dataclass(frozen=True)
class Context:
    """What an operator may know about the current population besides its own inputs.

    population: genomes, shape (P, L). ranks: shape (P,), 0 = best, a permutation of
    0..P-1 under the run's constraint handling. progress: fraction of the run done, in [0, 1]
    (for annealed settings). encoding: the genome encoding.
    """

    population: Genome
    ranks: NDArray[np.intp]
    progress: float
    encoding: EncodingName


SelectionFn = Callable[[np.random.Generator, NDArray[np.intp], int, Any], NDArray[np.intp]]
CrossoverFn = Callable[[np.random.Generator, Genome, Context, Any], Genome]
VariationFn = Callable[[np.random.Generator, Genome, Context, Any], Genome]


@dataclass(frozen=True, kw_only=True)
class Operator(Generic[S]):
    """Common declaration: name, settings model, accepted encodings."""

    kind: ClassVar[OperatorKind]
    name: str
    settings_model: type[S]
    encodings: frozenset[EncodingName]
    description: str = ""

    def settings(self, values: dict[str, Any] | None = None) -> S:
        """Validated settings (defaults filled in); raises pydantic.ValidationError."""
        return self.settings_model.model_validate(values or {})


@dataclass(frozen=True, kw_only=True)
class SelectionOperator(Operator[S]):
    """Selection: ``fn(rng, ranks (P,), n, settings) -> indices (n,)`` into the population.

    ranks: 0 = best. A selection operator sees ranks only, never raw objectives, so Deb's
    feasibility rules or the static penalty apply to every selection scheme alike.
    """

    kind: ClassVar[OperatorKind] = "selection"
    function: SelectionFn

    def __call__(
        self, rng: np.random.Generator, ranks: NDArray[np.intp], n: int, settings: S
    ) -> NDArray[np.intp]:
        out = np.asarray(self.function(rng, ranks, n, settings))
        if out.shape != (n,) or not np.issubdtype(out.dtype, np.integer):
            raise TypeError(
                f"selection '{self.name}' returned {out.shape} {out.dtype}, "
                f"expected ({n},) integers"
            )
        if n and (out.min() < 0 or out.max() >= ranks.shape[0]):
            raise ValueError(f"selection '{self.name}' returned an index outside the population")
        return out.astype(np.intp, copy=False)


@dataclass(frozen=True, kw_only=True)
class CrossoverOperator(Operator[S]):
    """Recombination: ``fn(rng, parents (n_parents, n, L), context, settings)``.

    Returns children of shape (n_children, n, L).

    The engine forms n matings from the selected parents; each mating yields n_children
    offspring. The function applies its own crossover probability (a mating that is not
    crossed returns copies of its parents).
    """

    kind: ClassVar[OperatorKind] = "crossover"
    function: CrossoverFn
    n_parents: int = 2
    n_children: int = 2

    def __call__(
        self, rng: np.random.Generator, parents: Genome, context: Context, settings: S
    ) -> Genome:
        out = np.asarray(self.function(rng, parents, context, settings))
        expected = (self.n_children, *parents.shape[1:])
        if out.shape != expected or out.dtype != parents.dtype:
            raise TypeError(
                f"crossover '{self.name}' returned {out.shape} {out.dtype}, "
                f"expected {expected} {parents.dtype}"
            )
        return out


@dataclass(frozen=True, kw_only=True)
class _Variation(Operator[S]):
    """Shared wrapper of mutation and inversion: ``fn(rng, genomes (n, L), context, settings)``."""

    function: VariationFn

    def __call__(
        self, rng: np.random.Generator, genomes: Genome, context: Context, settings: S
    ) -> Genome:
        out = np.asarray(self.function(rng, genomes, context, settings))
        if out.shape != genomes.shape or out.dtype != genomes.dtype:
            raise TypeError(
                f"{self.kind} '{self.name}' returned {out.shape} {out.dtype}, "
                f"expected {genomes.shape} {genomes.dtype}"
            )
        return out


@dataclass(frozen=True, kw_only=True)
class MutationOperator(_Variation[S]):
    """Mutation: ``fn(rng, genomes (n, L), context, settings) -> genomes (n, L)``."""

    kind: ClassVar[OperatorKind] = "mutation"


@dataclass(frozen=True, kw_only=True)
class InversionOperator(_Variation[S]):
    """Inversion (reordering): ``fn(rng, genomes (n, L), context, settings) -> genomes (n, L)``."""

    kind: ClassVar[OperatorKind] = "inversion"


def identity(rng: np.random.Generator, genomes: Genome, context: Context, settings: Any) -> Genome:
    """The operator that changes nothing (``mutation: none``, ``inversion: none``)."""
    return genomes
