"""Every run of a sweep validated before any starts, each with the hash `--resume` compares.

A run's problem hash covers what decides its result: the resolved problem (``config``, GA
settings and seed included), the overrides, the bytes of its URDF, the solve options and the
jerkplan version. A run whose folder holds a complete result with the same hash is not run
again by ``--resume``.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from jerkplan.batch.spec import RunSpec, SweepSpec
from jerkplan.errors import InputError
from jerkplan.version import __version__

if TYPE_CHECKING:
    from jerkplan.problem.model import Problem


@dataclass(frozen=True)
class RunTask:
    """What a worker needs to solve one run: no file is read on the worker's side.

    Attributes:
        index, name: the run's place and folder name.
        problem: the resolved problem, its robot's Pinocchio model included (pickled as is).
        solve: keyword options for `jerkplan.api.solve`.
    """

    index: int
    name: str
    problem: Problem
    solve: dict[str, Any]


@dataclass(frozen=True)
class PlannedRun:
    """A validated run: its spec, its task and its problem hash."""

    spec: RunSpec
    task: RunTask
    problem_hash: str

    @property
    def seed(self) -> int:
        return int(self.task.problem.ga.seed)


def _canonical(data: Any) -> bytes:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False).encode()


def problem_hash(problem: Problem, solve: dict[str, Any]) -> str:
    """SHA-256 of the resolved problem, its URDF's bytes, the solve options and the version."""
    urdf = problem.robot.urdf_path
    urdf_digest = hashlib.sha256(Path(urdf).read_bytes()).hexdigest()
    config = {**problem.config, "robot": dict(problem.config["robot"])}
    del config["robot"]["urdf"]  # its bytes count, not where the checkout is: shards may
    document = {  # run in different folders and still merge
        "config": config,
        "overrides": problem.overrides,
        "urdf_sha256": urdf_digest,
        "solve": solve,
        "jerkplan": __version__,
    }
    return hashlib.sha256(_canonical(document)).hexdigest()


def sweep_hash(runs: list[PlannedRun]) -> str:
    """SHA-256 of every run's name and problem hash: shards of one sweep share it."""
    return hashlib.sha256(
        _canonical([[run.spec.name, run.problem_hash] for run in runs])
    ).hexdigest()


def plan_sweep(spec: SweepSpec) -> list[PlannedRun]:
    """Load and validate the problem of every run of ``spec``, in order.

    Raises:
        InputError: the first run whose problem is bad, its message naming the run and the
            override (``run knots=0: problem.yaml: --set task.knots=0: ...``), or whose
            memory estimate is over the budget (`jerkplan.problem.budget`).
    """
    from jerkplan.problem.budget import budget_from, check_memory
    from jerkplan.problem.loader import load_problem

    budget = budget_from(None)  # JERKPLAN_MAX_MEMORY, else the default: per run, as solve
    polish = bool(spec.solve.get("polish", True))
    knots_checked: set[tuple[int, int]] = set()
    planned = []
    for run in spec.runs():
        try:
            problem = load_problem(spec.problem, run.overrides)
            check_memory(problem, budget, population=problem.ga.population, polish=polish)
            _check_knots(spec.solve.get("knots"), problem, knots_checked)
        except InputError as exc:
            raise InputError(f"run {run.name}: {exc}", file=spec.path, field=None) from None
        options = dict(spec.solve)
        if problem.has_front:
            options = front_options(options, f"run {run.name}", spec.path)
        planned.append(
            PlannedRun(
                spec=run,
                task=RunTask(run.index, run.name, problem, options),
                problem_hash=problem_hash(problem, spec.solve),
            )
        )
    return planned


def _check_knots(knots: Any, problem: Problem, checked: set[tuple[int, int]]) -> None:
    """A ``solve: {knots: FILE}`` that a run cannot read is refused before any run (each
    shape of problem checked once): a missing or malformed file is bad input, not a run
    that fails."""
    if knots is None:
        return
    shape = (problem.spline.n_knots, problem.spline.n_joints)
    if shape in checked:
        return
    from jerkplan.problem.knots_file import load_knots

    load_knots(Path(knots), problem)
    checked.add(shape)


def front_options(solve: dict[str, Any], run: str, file: Path) -> dict[str, Any]:
    """The ``solve:`` options a front run takes (those of `jerkplan.api.solve_front`).

    Raises:
        InputError: an option ``solve_front`` does not take is set to other than its default.
    """
    import inspect

    from jerkplan import api

    takes = inspect.signature(api.solve_front).parameters
    defaults = inspect.signature(api.solve).parameters
    taken = sorted(name for name in solve if name in takes)
    for name, value in solve.items():
        if name not in takes and value != defaults[name].default:
            raise InputError(
                f"{run}: solve option {name} does not apply to a problem with several "
                f"objectives (a Pareto front); it takes {', '.join(taken)}",
                file=file,
                field=f"solve.{name}",
            )
    return {name: value for name, value in solve.items() if name in takes}


def shard_of(runs: list[PlannedRun], shard: tuple[int, int] | None) -> list[PlannedRun]:
    """Shard ``(i, n)`` (1-based) holds the runs whose index is ``i - 1`` modulo ``n``."""
    if shard is None:
        return runs
    i, n = shard
    return [run for run in runs if run.spec.index % n == i - 1]
