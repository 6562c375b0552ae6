"""Operators by kind and name, open to third parties through entry points.

Built-in operators are registered on import. Third-party operators are published in the
entry-point group ``jerkplan.operators``; each entry point's name is the operator's name and
it loads to an operator declaration (a :class:`~jerkplan.ga.operators.base.SelectionOperator`,
``CrossoverOperator``, ``MutationOperator``, ``InversionOperator`` or ``SurvivalOperator``),
stateless (``function=``) or stateful (``factory=``, instantiated afresh for every run; see
:mod:`jerkplan.ga.operators.base`). Entry points are read lazily: only when a name is not
built in, or when the operators of a kind are listed.

Example, in a plug-in's pyproject.toml (a complete one: plugins/jerkplan-example-operators)::

    [project.entry-points."jerkplan.operators"]
    arith = "my_plugin.ops:ARITHMETIC"   # a CrossoverOperator(name="arith", ...)

Built in are the operators some preset uses, and only those. The ones that used to be built in
and that no preset uses are in :data:`RETIRED`: a name there that no plug-in provides is
refused with where the operator went (the example plug-in, bench/, or nowhere).
"""

from __future__ import annotations

import importlib.metadata
import warnings
from typing import Any, TypeVar

from jerkplan.ga.operators import (
    cma,
    crossover,
    inversion,
    lshade,
    mutation,
    nsga2,
    selection,
    survival,
)
from jerkplan.ga.operators.base import (
    OPERATOR_KINDS,
    CrossoverOperator,
    InversionOperator,
    MutationOperator,
    Operator,
    OperatorKind,
    SelectionOperator,
    SurvivalOperator,
)

ENTRY_POINT_GROUP = "jerkplan.operators"
PLUGIN_PACKAGE = "jerkplan-example-operators"

_IN_PLUGIN = (
    f"it now lives in the plug-in package {PLUGIN_PACKAGE}, which is not installed; install "
    f"it from jerkplan's source tree with `pip install plugins/{PLUGIN_PACKAGE}` "
    "(`make install` does)"
)
_IN_BENCH = (
    "only a benchmark compared with it, so it now lives in bench/ (bench/operators.py "
    "registers it for the benchmarks' own runs); "
)
RETIRED: dict[tuple[OperatorKind, str], str] = {
    ("selection", "ranking"): _IN_PLUGIN,
    ("crossover", "one-point"): _IN_PLUGIN,
    ("crossover", "two-point"): _IN_PLUGIN,
    ("crossover", "blend"): _IN_PLUGIN,
    ("mutation", "gaussian"): _IN_PLUGIN,
    ("crossover", "shade"): _IN_BENCH + "use 'lshade', the default preset's L-SHADE",
    ("selection", "shuffled-tournament"): _IN_BENCH
    + "use 'crowded-tournament', the nsga2 preset's",
    ("selection", "dominance-tournament"): _IN_BENCH
    + "use 'crowded-tournament', the nsga2 preset's",
    ("selection", "random"): "it was removed, as nothing used it; 'permutation' selects "
    "without pressure (every individual once per generation)",
}
"""Operators built in up to jerkplan 0.2.0 that no preset uses: where each went."""

_BUILTIN: dict[tuple[OperatorKind, str], Operator[Any]] = {}
_PLUGINS: dict[tuple[OperatorKind, str], Operator[Any]] = {}
_LOADED_ENTRY_POINTS: set[str] = set()


def register(operator: Operator[Any], *, replace: bool = False) -> Operator[Any]:
    """Register an operator in-process (tests, notebooks). Returns it, so it can decorate."""
    key = (operator.kind, operator.name)
    if not replace and (key in _BUILTIN or key in _PLUGINS):
        raise ValueError(f"{operator.kind} operator '{operator.name}' is already registered")
    _PLUGINS[key] = operator
    return operator


def unregister(kind: OperatorKind, name: str) -> None:
    """Remove a non-built-in operator (no error if absent)."""
    _PLUGINS.pop((kind, name), None)


def _load_entry_points(name: str | None = None) -> None:
    """Load the group's entry points (all, or only those called ``name``) not yet loaded."""
    eps = importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)
    for ep in eps:
        if (name is not None and ep.name != name) or ep.value in _LOADED_ENTRY_POINTS:
            continue
        _LOADED_ENTRY_POINTS.add(ep.value)
        obj = ep.load()
        if not isinstance(obj, Operator) or not hasattr(obj, "kind"):
            warnings.warn(
                f"entry point '{ep.name} = {ep.value}' in group {ENTRY_POINT_GROUP} is not a "
                f"jerkplan operator (found {type(obj).__name__}); ignored",
                stacklevel=3,
            )
            continue
        if obj.name != ep.name:
            warnings.warn(
                f"entry point '{ep.name}' loads operator named '{obj.name}'; "
                f"registered as '{ep.name}'",
                stacklevel=3,
            )
        key = (obj.kind, ep.name)
        if key in _BUILTIN:
            warnings.warn(
                f"entry point '{ep.name}' would shadow the built-in {obj.kind} operator; ignored",
                stacklevel=3,
            )
            continue
        _PLUGINS.setdefault(key, obj)


def get(kind: OperatorKind, name: str) -> Operator[Any]:
    """The operator of this kind and name; raises KeyError naming the known ones."""
    key = (kind, name)
    if key in _BUILTIN:
        return _BUILTIN[key]
    if key not in _PLUGINS:
        _load_entry_points(name)
    if key in _PLUGINS:
        return _PLUGINS[key]
    if key in RETIRED:
        raise KeyError(f"{kind} operator '{name}' is no longer built in: {RETIRED[key]}")
    raise KeyError(f"unknown {kind} operator '{name}'; known: {', '.join(names(kind))}")


def selection_op(name: str) -> SelectionOperator[Any]:
    """The selection operator called ``name`` (typed lookup)."""
    return _typed(get("selection", name), SelectionOperator)


def crossover_op(name: str) -> CrossoverOperator[Any]:
    """The crossover operator called ``name`` (typed lookup)."""
    return _typed(get("crossover", name), CrossoverOperator)


def mutation_op(name: str) -> MutationOperator[Any]:
    """The mutation operator called ``name`` (typed lookup)."""
    return _typed(get("mutation", name), MutationOperator)


def inversion_op(name: str) -> InversionOperator[Any]:
    """The inversion operator called ``name`` (typed lookup)."""
    return _typed(get("inversion", name), InversionOperator)


def survival_op(name: str) -> SurvivalOperator[Any]:
    """The survival (replacement) operator called ``name`` (typed lookup)."""
    return _typed(get("survival", name), SurvivalOperator)


T = TypeVar("T", bound=Operator[Any])


def _typed(op: Operator[Any], cls: type[T]) -> T:
    if not isinstance(op, cls):
        raise TypeError(
            f"{op.kind} operator '{op.name}' is a {type(op).__name__}, not {cls.__name__}"
        )
    return op


def names(kind: OperatorKind) -> list[str]:
    """Sorted names of every operator of this kind, entry points included."""
    _load_entry_points()
    return sorted({n for (k, n) in (*_BUILTIN, *_PLUGINS) if k == kind})


def catalogue() -> dict[str, dict[str, dict[str, Any]]]:
    """Every operator: encodings, description, whether stateful, default settings (docs)."""
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for kind in OPERATOR_KINDS:
        out[kind] = {}
        for n in names(kind):
            op = get(kind, n)
            out[kind][n] = {
                "encodings": sorted(op.encodings),
                "description": op.description,
                "stateful": op.stateful,
                "settings": op.settings().model_dump(),
            }
    return out


def _reset_plugins() -> None:
    """Forget plug-ins and loaded entry points (tests only)."""
    _PLUGINS.clear()
    _LOADED_ENTRY_POINTS.clear()


for _module in (selection, crossover, lshade, cma, mutation, inversion, survival, nsga2):
    for _op in _module.OPERATORS:
        _BUILTIN[(_op.kind, _op.name)] = _op
