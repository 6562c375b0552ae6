"""Operator contracts: a declaration around a pure function, or around a per-run factory.

Every operator declares its kind, its name, the encodings it accepts and a pydantic model of
its settings (validated ranges, documented defaults). The wrapper checks the shape and dtype
of what an operator returns, so a third-party plug-in cannot silently corrupt a population.

Genomes are arrays of shape (n, L): ``uint8`` 0/1 bits for the binary and Gray encodings,
``float64`` in [0, 1] for the real encoding (see :mod:`jerkplan.ga.encoding`).

The contract, for all five kinds (selection, crossover, mutation, inversion, survival):

- **Stateless**: ``function=`` a pure function ``fn(rng, inputs..., settings)``; the
  declaration is a frozen singleton, exactly as before.
- **Stateful** (self-adaptive DE, success-based parameter control, ...): ``factory=`` a
  callable ``factory(run: RunInfo, settings) -> instance``, called once at the start of every
  run, so no state survives from one run to the next. The instance is called like the
  function without ``settings`` (``instance(rng, inputs...)``) and may define
  ``tell(rng, outcome: Outcome) -> None``, called once per generation after survival with
  the survivors, the parents' and children's objectives and violations.

The engine turns every declaration into a per-run :class:`Instance` with
:meth:`Operator.start`; stateless declarations need nothing for that. Variation operators
(crossover, mutation, inversion) see a :class:`Context`: the population with its objectives,
total violations and ranks, and the population index of each child's parent(s). Selection
sees ranks only, so every scheme applies the run's constraint handling alike; an operator
declared with ``needs_front=True`` also gets a read-only :class:`FrontRecord` (objectives,
total violation, crowding distance), for tournaments by domination. Survival sees a
:class:`Pool` (population then offspring) and returns the indices of the next population.
Every random draw must come from the ``rng`` handed in: one Generator per run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar, Generic, Literal, Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict

from jerkplan.ga import ranking
from jerkplan.ga.encoding import ENCODINGS, EncodingName
from jerkplan.ga.ranking import ConstraintHandling

OperatorKind = Literal["selection", "crossover", "mutation", "inversion", "survival"]
OPERATOR_KINDS: tuple[OperatorKind, ...] = (
    "selection",
    "crossover",
    "mutation",
    "inversion",
    "survival",
)
ALL_ENCODINGS: frozenset[EncodingName] = frozenset(ENCODINGS)
BINARY_ENCODINGS: frozenset[EncodingName] = frozenset({"binary", "gray"})
REAL_ENCODING: frozenset[EncodingName] = frozenset({"real"})

Genome = NDArray[Any]
Indices = NDArray[np.intp]
Floats = NDArray[np.float64]


class OperatorSettings(BaseModel):
    """Base of every operator's settings model: strict, immutable, no unknown keys."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class NoSettings(OperatorSettings):
    """For operators without parameters."""


S = TypeVar("S", bound=OperatorSettings)


@dataclass(frozen=True)
class RunInfo:
    """What a stateful operator's factory learns about the run it is created for.

    population: P; offspring: children evaluated per generation after the first (n);
    generations: the run's generation limit (the initial population counts as 1);
    length: genome length L; dims: decision parameters D.
    """

    seed: int
    population: int
    offspring: int
    generations: int
    encoding: EncodingName
    length: int
    dims: int
    constraint_handling: ConstraintHandling = "deb"
    penalty_weight: float = 1000.0
    elitism: int = 0


def _nan(n: int) -> Floats:
    return np.full(n, np.nan)


@dataclass(frozen=True)
class Context:
    """What a variation operator may know about the current population besides its inputs.

    population: genomes, shape (P, L). ranks: shape (P,), 0 = best, a permutation of
    0..P-1 under the run's constraint handling. progress: fraction of the run done, in [0, 1]
    (for annealed settings). encoding: the genome encoding.
    objective: shape (P,), NaN replaced by inf. violation: shape (P,), total normalised
    violation (0 = feasible). parents: shape (n_parents, m), the population index of each of
    the m matings' parents (``parents[0]`` is a DE target). lineage: shape (n,), the
    population index of each child's own parent (child c of a mating from its parent c).
    generation: the current population's number (1 = the initial one).

    The engine fills every field. A hand-made context (an operator's unit test) may leave
    out the last five: objective and violation are then NaN, parents and lineage empty.
    """

    population: Genome
    ranks: Indices
    progress: float
    encoding: EncodingName
    objective: Floats = field(default_factory=lambda: _nan(0))
    violation: Floats = field(default_factory=lambda: _nan(0))
    parents: Indices = field(default_factory=lambda: np.zeros((1, 0), dtype=np.intp))
    lineage: Indices = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    generation: int = 0

    def __post_init__(self) -> None:
        P = self.population.shape[0]
        for name in ("objective", "violation"):
            if getattr(self, name).shape[0] == 0 and P:
                object.__setattr__(self, name, _nan(P))


@dataclass(frozen=True)
class FrontRecord:
    """What a ``needs_front`` selection operator sees besides the ranks (read-only arrays).

    objectives: (P, M), every one minimised, NaN -> inf. violation: (P,), the total
    normalised violation (0 = feasible). crowding: (P,), each member's crowding distance
    within its non-dominated front (inf at a front's extremes), as the engine computed it.
    """

    objectives: Floats
    violation: Floats
    crowding: Floats

    def __post_init__(self) -> None:
        for name in ("objectives", "violation", "crowding"):
            arr = np.array(getattr(self, name), dtype=np.float64)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)


@dataclass(frozen=True)
class Pool:
    """What survival chooses from: the population (indices 0..P-1) then the offspring.

    genomes: shape (P + n, L). objective, violation: shape (P + n,), violation the total
    normalised one. lineage: shape (n,), the population index of each child's own parent.
    size: P, the population size to return. objectives: shape (P + n, M), every objective
    of a multi-objective run (None in a single-objective one, where ``objective`` is all).
    """

    genomes: Genome
    objective: Floats
    violation: Floats
    lineage: Indices
    size: int
    constraint_handling: ConstraintHandling = "deb"
    penalty_weight: float = 1000.0
    elitism: int = 0
    objectives: Floats | None = None

    def order(self, idx: Indices | None = None) -> Indices:
        """Indices (into the pool) of ``idx`` (default all), best first, ties by index."""
        sub = np.arange(self.objective.shape[0], dtype=np.intp) if idx is None else idx
        o = ranking.order(
            self.objective[sub],
            self.violation[sub],
            self.constraint_handling,
            self.penalty_weight,
        )
        return sub[o]


@dataclass(frozen=True)
class Outcome:
    """What a generation did, told to every operator after survival.

    population: the genomes the generation started from, shape (P, L), with objective and
    violation (total normalised), shape (P,). parents (n_parents, m) and lineage (n,) as in
    :class:`Context`. children: the evaluated offspring, shape (n, L), with child_objective
    and child_violation, shape (n,). survivors: shape (P,), the next population as indices
    into [population; children] (``i < P`` a member kept, ``P + j`` child j).
    generation: the number of the next population.
    """

    generation: int
    population: Genome
    objective: Floats
    violation: Floats
    parents: Indices
    lineage: Indices
    children: Genome
    child_objective: Floats
    child_violation: Floats
    survivors: Indices
    constraint_handling: ConstraintHandling = "deb"
    penalty_weight: float = 1000.0

    @property
    def survived(self) -> NDArray[np.bool_]:
        """Shape (n,): child j is in the next population."""
        P = self.population.shape[0]
        mask = np.zeros(self.children.shape[0], dtype=bool)
        mask[self.survivors[self.survivors >= P] - P] = True
        return mask

    @property
    def kept(self) -> NDArray[np.bool_]:
        """Shape (P,): member i of the population is in the next one (else replaced)."""
        P = self.population.shape[0]
        mask = np.zeros(P, dtype=bool)
        mask[self.survivors[self.survivors < P]] = True
        return mask

    @property
    def parent_objective(self) -> Floats:
        """Shape (n,): the objective of each child's own parent."""
        return self.objective[self.lineage]

    @property
    def parent_violation(self) -> Floats:
        """Shape (n,): the total violation of each child's own parent."""
        return self.violation[self.lineage]

    @property
    def improved(self) -> NDArray[np.bool_]:
        """Shape (n,): child j is strictly better than its own parent (the run's rules)."""
        return ranking.better(
            self.child_objective,
            self.child_violation,
            self.parent_objective,
            self.parent_violation,
            self.constraint_handling,
            self.penalty_weight,
        )


SelectionFn = Callable[[np.random.Generator, Indices, int, Any], Indices]
FrontSelectionFn = Callable[[np.random.Generator, Indices, int, FrontRecord, Any], Indices]
CrossoverFn = Callable[[np.random.Generator, Genome, Context, Any], Genome]
VariationFn = Callable[[np.random.Generator, Genome, Context, Any], Genome]
SurvivalFn = Callable[[np.random.Generator, Pool, Any], Indices]


class Stateful(Protocol):
    """A per-run operator instance made by a factory: callable, with an optional ``tell``.

    ``__call__(rng, *inputs)``: the inputs of the kind's function, without settings.
    ``tell(rng, outcome)`` (optional): the generation's :class:`Outcome`, after survival.
    """

    def __call__(self, rng: np.random.Generator, *inputs: Any) -> Any: ...


Factory = Callable[[RunInfo, Any], Callable[..., Any]]
"""``factory(run, settings) -> instance``, the instance a :class:`Stateful`."""


class Instance:
    """One run's operator: checks what it returns; :meth:`tell` forwards the outcome.

    Made by :meth:`Operator.start`; the engine calls it with the inputs of its kind.
    """

    def __init__(self, declaration: Operator[Any], call: Callable[..., Any]) -> None:
        self.declaration = declaration
        self._call = call
        self._tell: Callable[[np.random.Generator, Outcome], None] | None = getattr(
            call, "tell", None
        )

    @property
    def name(self) -> str:
        return self.declaration.name

    def __call__(self, rng: np.random.Generator, *inputs: Any) -> Any:
        return self.declaration.check(self._call(rng, *inputs), *inputs)

    def tell(self, rng: np.random.Generator, outcome: Outcome) -> None:
        """Hand the generation's outcome to a stateful operator (no-op for stateless)."""
        if self._tell is not None:
            self._tell(rng, outcome)


@dataclass(frozen=True, kw_only=True)
class Operator(Generic[S]):
    """Common declaration: name, settings model, accepted encodings, function or factory.

    Exactly one of ``function`` (stateless) and ``factory`` (stateful) is given.
    """

    kind: ClassVar[OperatorKind]
    name: str
    settings_model: type[S]
    encodings: frozenset[EncodingName]
    description: str = ""
    function: Callable[..., Any] | None = None
    factory: Factory | None = None

    def __post_init__(self) -> None:
        if (self.function is None) == (self.factory is None):
            raise TypeError(
                f"{self.kind} operator '{self.name}': give exactly one of function and factory"
            )

    @property
    def stateful(self) -> bool:
        """Whether the operator is created per run (it has a factory)."""
        return self.factory is not None

    def settings(self, values: dict[str, Any] | None = None) -> S:
        """Validated settings (defaults filled in); raises pydantic.ValidationError."""
        return self.settings_model.model_validate(values or {})

    def start(self, run: RunInfo, settings: S) -> Instance:
        """This operator's instance for one run (a fresh factory product if stateful)."""
        if self.factory is not None:
            return Instance(self, self.factory(run, settings))
        fn = self.function
        assert fn is not None

        def call(rng: np.random.Generator, *inputs: Any) -> Any:
            return fn(rng, *inputs, settings)

        return Instance(self, call)

    def __call__(self, rng: np.random.Generator, *inputs: Any) -> Any:
        """Stateless use: ``op(rng, *inputs, settings)``, checked."""
        if self.function is None:
            raise TypeError(
                f"{self.kind} operator '{self.name}' is stateful: call .start(run, settings) "
                "and use the instance it returns"
            )
        return self.check(self.function(rng, *inputs), *inputs[:-1])

    def check(self, out: Any, *inputs: Any) -> Any:
        """What the operator returned, checked against its inputs (raises TypeError).

        Every operator kind (the subclasses below) defines it; a bare `Operator` has no kind.
        """
        raise TypeError(f"{type(self).__name__} is not an operator kind; it checks nothing")


@dataclass(frozen=True, kw_only=True)
class SelectionOperator(Operator[S]):
    """Selection: ``fn(rng, ranks (P,), n, settings) -> indices (n,)`` into the population.

    ranks: 0 = best. A selection operator sees ranks only, never raw objectives, so Deb's
    feasibility rules or the static penalty apply to every selection scheme alike.
    A stateful instance is called ``instance(rng, ranks, n)``.

    needs_front: the operator compares members by domination and crowding, so it is called
    ``fn(rng, ranks, n, front, settings)`` with a :class:`FrontRecord` of the population
    (a stateful instance ``instance(rng, ranks, n, front)``). Off for every other operator.
    """

    kind: ClassVar[OperatorKind] = "selection"
    function: SelectionFn | FrontSelectionFn | None = None
    needs_front: bool = False

    def check(self, out: Any, *inputs: Any) -> Indices:
        ranks, n = inputs[0], int(inputs[1])
        arr = np.asarray(out)
        if arr.shape != (n,) or not np.issubdtype(arr.dtype, np.integer):
            raise TypeError(
                f"selection '{self.name}' returned {arr.shape} {arr.dtype}, "
                f"expected ({n},) integers"
            )
        if n and (arr.min() < 0 or arr.max() >= ranks.shape[0]):
            raise ValueError(f"selection '{self.name}' returned an index outside the population")
        return arr.astype(np.intp, copy=False)


@dataclass(frozen=True, kw_only=True)
class CrossoverOperator(Operator[S]):
    """Recombination: ``fn(rng, parents (n_parents, m, L), context, settings)``.

    Returns children of shape (n_children, m, L).

    The engine forms m matings from the selected parents (``context.parents`` holds their
    population indices); each mating yields n_children offspring. The function applies its
    own crossover probability (a mating that is not crossed returns copies of its parents).
    A stateful instance is called ``instance(rng, parents, context)``.
    """

    kind: ClassVar[OperatorKind] = "crossover"
    function: CrossoverFn | None = None
    n_parents: int = 2
    n_children: int = 2

    def check(self, out: Any, *inputs: Any) -> Genome:
        parents: Genome = inputs[0]
        arr = np.asarray(out)
        expected = (self.n_children, *parents.shape[1:])
        if arr.shape != expected or arr.dtype != parents.dtype:
            raise TypeError(
                f"crossover '{self.name}' returned {arr.shape} {arr.dtype}, "
                f"expected {expected} {parents.dtype}"
            )
        return arr


@dataclass(frozen=True, kw_only=True)
class _Variation(Operator[S]):
    """Shared wrapper of mutation and inversion: ``fn(rng, genomes (n, L), context, settings)``.

    Row j of ``genomes`` is the child whose own parent is ``context.lineage[j]``.
    A stateful instance is called ``instance(rng, genomes, context)``.
    """

    function: VariationFn | None = None

    def check(self, out: Any, *inputs: Any) -> Genome:
        genomes: Genome = inputs[0]
        arr = np.asarray(out)
        if arr.shape != genomes.shape or arr.dtype != genomes.dtype:
            raise TypeError(
                f"{self.kind} '{self.name}' returned {arr.shape} {arr.dtype}, "
                f"expected {genomes.shape} {genomes.dtype}"
            )
        return arr


@dataclass(frozen=True, kw_only=True)
class MutationOperator(_Variation[S]):
    """Mutation: ``fn(rng, genomes (n, L), context, settings) -> genomes (n, L)``."""

    kind: ClassVar[OperatorKind] = "mutation"


@dataclass(frozen=True, kw_only=True)
class InversionOperator(_Variation[S]):
    """Inversion (reordering): ``fn(rng, genomes (n, L), context, settings) -> genomes (n, L)``."""

    kind: ClassVar[OperatorKind] = "inversion"


@dataclass(frozen=True, kw_only=True)
class SurvivalOperator(Operator[S]):
    """Survival: ``fn(rng, pool, settings) -> indices (P,)`` into the :class:`Pool`.

    Index i < P keeps member i of the population, P + j takes child j; the order returned
    is the next population's order. A stateful instance is called ``instance(rng, pool)``.
    """

    kind: ClassVar[OperatorKind] = "survival"
    function: SurvivalFn | None = None

    def check(self, out: Any, *inputs: Any) -> Indices:
        pool: Pool = inputs[0]
        arr = np.asarray(out)
        if arr.shape != (pool.size,) or not np.issubdtype(arr.dtype, np.integer):
            raise TypeError(
                f"survival '{self.name}' returned {arr.shape} {arr.dtype}, "
                f"expected ({pool.size},) integers"
            )
        if arr.size and (arr.min() < 0 or arr.max() >= pool.objective.shape[0]):
            raise ValueError(f"survival '{self.name}' returned an index outside the pool")
        return arr.astype(np.intp, copy=False)


def identity(rng: np.random.Generator, genomes: Genome, context: Context, settings: Any) -> Genome:
    """The operator that changes nothing (``mutation: none``, ``inversion: none``)."""
    return genomes
