"""The public Python API: what the commands do, for a notebook or another program.

Example::

    from jerkplan import load_problem, solve, evaluate

    problem = load_problem("configs/planar2dof.yaml")
    solution = solve(problem, seed=3)
    print(solution.status, solution.objective)     # feasible 2.50834...
    solution.write("out/planar2dof.csv")           # the CSV and result.json, as `jerkplan solve`

    paper = evaluate(problem, "configs/paper-knots.yaml")
    print(paper.status, paper.report.limits)

    tradeoff = solve(load_problem("configs/planar2dof-tradeoff.yaml"))
    print(tradeoff.front.objectives[tradeoff.knee])  # a Pareto front; the solution is its knee
    other = evaluate(tradeoff.problem, front=tradeoff, pick=0)  # as `evaluate --front --pick`

The command line is built on these functions (`jerkplan.cli` imports nothing below this
module and the sweep's `jerkplan.batch`), so both give the same results, byte for byte.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from jerkplan.bound.branch import DEFAULT_NODES, DEFAULT_TOLERANCE, Proof
from jerkplan.bound.lp import KinematicBound, kinematic_bound
from jerkplan.bound.lp import certified as meets_every_limit
from jerkplan.bound.shortest import ShortestDuration
from jerkplan.bound.shortest import shortest_duration as _shortest_duration
from jerkplan.errors import InputError
from jerkplan.ga.settings import GASettings
from jerkplan.ga.termination import most_generations
from jerkplan.ga.types import GenerationRecord
from jerkplan.limits import JudgementCache
from jerkplan.output.diagnosis_parts import diagnosis_info
from jerkplan.output.export import FORMATS as EXPORT_FORMATS
from jerkplan.output.export import Exported
from jerkplan.output.export import export_result as _export_result
from jerkplan.output.paths import check_output_paths
from jerkplan.output.result_data import ResultData
from jerkplan.output.result_parts import SolveParts, ga_block, solve_parts
from jerkplan.output.result_schema import (
    DiagnosisInfo,
    DynamicDiagnosisInfo,
    EvaluatedTime,
    KinematicDiagnosisInfo,
    ProofInfo,
    TimeInfo,
)
from jerkplan.output.time_parts import evaluated_time, time_info
from jerkplan.output.writer import WrittenResult, write_trajectory
from jerkplan.planning.durations import at_durations
from jerkplan.planning.evaluation import knot_time, searches_time
from jerkplan.planning.objectives import UNITS
from jerkplan.planning.outcome import Front, SolveOutcome
from jerkplan.planning.report import TrajectoryReport, build_report
from jerkplan.planning.run import solve as _solve
from jerkplan.planning.solve import SolveOptions, effective_settings
from jerkplan.problem.budget import budget_from
from jerkplan.problem.budget import check_memory as _check_memory
from jerkplan.problem.free_durations import TIME_OBJECTIVE
from jerkplan.problem.knot_durations import check_free, knot_durations
from jerkplan.problem.knots_file import load_knots
from jerkplan.problem.loader import load_problem as _load_problem
from jerkplan.problem.model import FloatArray, JointBounds, Problem
from jerkplan.problem.overrides import parse_overrides
from jerkplan.robot.catalog import RobotEntry, list_robots
from jerkplan.robot.describe import RobotDescription
from jerkplan.robot.describe import describe_robot as _describe_robot

if TYPE_CHECKING:
    from jerkplan.output.json_schemas import SchemaName
    from jerkplan.output.plots import PlotReport

__all__ = [
    "EXPORT_FORMATS",
    "UNITS",
    "DiagnosisInfo",
    "DynamicDiagnosisInfo",
    "EvaluatedTime",
    "Exported",
    "Figures",
    "FloatArray",
    "Front",
    "FrontOutcome",
    "GASettings",
    "GenerationRecord",
    "JointBounds",
    "KinematicBound",
    "KinematicDiagnosisInfo",
    "OnGeneration",
    "Problem",
    "Proof",
    "ResultData",
    "RobotDescription",
    "RobotEntry",
    "ShortestDuration",
    "Solution",
    "SolveOutcome",
    "TimeInfo",
    "TrajectoryReport",
    "WrittenResult",
    "bound_solution",
    "check_memory",
    "check_output_paths",
    "evaluate",
    "export_result",
    "generations_at_most",
    "list_robots",
    "load_problem",
    "lower_bound",
    "plot",
    "proof_document",
    "prove",
    "prove_bound",
    "read_result",
    "schema_text",
    "solve",
    "solve_front",
    "solve_settings",
]

FrontOutcome = Front
"""Deprecated since 0.3: the front is `Front` (``Solution.front``); its search, bound and
evaluations are the `SolveOutcome`'s (``Solution.outcome``)."""

OnGeneration = Callable[[GenerationRecord], None]
"""A progress callback, called with the `GenerationRecord` of every generation (a front's
has its size and hypervolume)."""


def load_problem(path: str | Path, overrides: Sequence[str] = ()) -> Problem:
    """Read, validate and resolve a problem file (raises `jerkplan.errors.InputError`).

    ``overrides`` are ``PATH=VALUE`` edits of the file's data, as ``--set`` takes them
    (``"task.knots=3"``, ``"limits.tau=[2, 2.5]"``); result.json records them.
    """
    return _load_problem(Path(path), parse_overrides(overrides))


@dataclass(frozen=True)
class Figures:
    """The figures a `plot` call drew: PNG (and GIF) files written, in order, and
    (figure name, reason) for each one the result could not feed."""

    written: tuple[Path, ...] = ()
    skipped: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class Solution:
    """A judged trajectory of one problem, from `solve` or `evaluate`; for a problem with
    several objectives, also the Pareto front it was picked from (its knee).

    Attributes:
        problem: the problem.
        x: the knots, shape (D,) (for a front: its knee's, ``front.x[knee]``).
        command: ``solve``, ``evaluate`` or ``bound``.
        outcome: what a one-objective solve did (bound, GA, polish); None otherwise.
        bound: the kinematic lower bound, when computed.
        started: ``time.perf_counter()`` when the work began (for ``wall_time_s``).
        front: the front of a several-objective solve (points (F, D), objectives (F, M),
            knee, ends, hypervolume), or None.
        judgements: the run's cold judgements, which its report, certificate and
            infeasibility list read (a fresh cache if None).
        proof: the branch and bound's proven bound against this solution (`prove`), or None.
        evaluated_time: the durations an `evaluate` of a problem with the time objective
            judged the knots at (result.json's ``time`` block, ``source`` ``knots``; its
            ``objective`` is then their total), or None.
    """

    problem: Problem
    x: FloatArray
    command: str
    outcome: SolveOutcome | None = None
    bound: KinematicBound | None = None
    started: float = field(default_factory=time.perf_counter)
    judgements: JudgementCache | None = field(default=None, compare=False, repr=False)
    proof: Proof | None = None
    evaluated_time: EvaluatedTime | None = field(default=None, compare=False)

    @cached_property
    def _cache(self) -> JudgementCache:
        return JudgementCache(self.problem) if self.judgements is None else self.judgements

    @cached_property
    def report(self) -> TrajectoryReport:
        """Samples, dynamics, margins and exact extremes of ``x``."""
        return build_report(self.problem, self.x, self._cache)

    @property
    def front(self) -> Front | None:
        """The Pareto front of a several-objective solve (``outcome.front``), or None."""
        return None if self.outcome is None else self.outcome.front

    @property
    def knee(self) -> int | None:
        """Row of ``x`` in ``front.x`` (the knee), or None without a front."""
        return None if self.front is None else self.front.knee

    @property
    def interrupted(self) -> bool:
        return self.outcome is not None and self.outcome.interrupted

    @property
    def certified(self) -> bool:
        """``x`` is the LP optimum and meets every limit: the global optimum (never for a
        front's knee)."""
        if self.front is not None:
            return False
        if self.outcome is not None:
            return self.outcome.certified
        return self.bound is not None and meets_every_limit(self.problem, self.bound, self._cache)

    @property
    def status(self) -> str:
        """``feasible``, ``infeasible`` or ``interrupted``, as in result.json."""
        if self.interrupted:
            return "interrupted"
        return "feasible" if self.report.feasible else "infeasible"

    @property
    def objective(self) -> float:
        """The exact objective of ``x`` (`Problem.minimised`), in the objective's unit."""
        return self.report.objective

    @cached_property
    def objective_values(self) -> dict[str, float]:
        """Every objective of the problem at ``x``, by kind, in their units: for a problem with
        several, each as the front CSV has it (judged as the front's points are); else the
        one objective."""
        if not self.problem.has_front:
            return {self.problem.minimised: self.objective}
        from jerkplan.limits.rules import Peaks
        from jerkplan.planning.objectives import ObjectivesFitness

        kinds = tuple(self.problem.objectives)
        values = ObjectivesFitness(self.problem, kinds, Peaks())(self.x[None, :]).objectives[0]
        return {kind: float(v) for kind, v in zip(kinds, values, strict=True)}

    @property
    def kinematically_infeasible(self) -> bool:
        """No knots meet the kinematic limits (the LP proved it; nothing was searched)."""
        return self.outcome is not None and self.outcome.kinematically_infeasible

    @property
    def time_info(self) -> TimeInfo | None:
        """result.json's ``time`` block (a solve with the time objective: the outer search
        over durations, ``outcome.time``), or None."""
        record = None if self.outcome is None else self.outcome.time
        return None if record is None else time_info(record)

    @property
    def diagnosis(self) -> DiagnosisInfo | None:
        """result.json's ``diagnosis`` (an infeasible one-objective solve: what it breaks,
        ``outcome.diagnosis``), or None."""
        record = None if self.outcome is None else self.outcome.diagnosis
        return None if record is None else diagnosis_info(record)

    def write(self, csv_path: str | Path) -> WrittenResult:
        """Write the trajectory CSV at ``csv_path`` and result.json beside it, atomically;
        for a front, ``<stem>-front.csv`` too (`WrittenResult.front_csv`)."""
        outcome = self.outcome
        if outcome is not None and outcome.front is not None:
            from jerkplan.output.front import write_front

            return write_front(
                self.problem,
                outcome,
                Path(csv_path),
                started=self.started,
                pick=self.knee,
            )
        lower_bound = self.bound.value if self.bound is not None else None
        return write_trajectory(
            self.problem,
            self.x,
            Path(csv_path),
            command=self.command,
            started=self.started,
            interrupted=self.interrupted,
            ga=ga_block(outcome) if outcome is not None else None,
            lower_bound=lower_bound,
            certified=self.certified,
            parts=self._parts(),
            report=self.report,
            evaluated_time=self.evaluated_time,
        )

    def _parts(self) -> SolveParts | None:
        """The keys a solve adds to result.json (the proof's too, when there is one)."""
        if self.outcome is None:
            return None
        parts = solve_parts(self.outcome, self.problem, self._cache)
        if self.proof is None:
            return parts
        return replace(parts, proof=ProofInfo(**proof_document(self.proof)))

    def plot(
        self,
        written: WrittenResult,
        folder: str | Path | None = None,
        *,
        figures: bool = True,
        animate: bool = False,
        frames: int | None = None,
        speed: float = 1.0,
    ) -> Figures:
        """Draw the figures of ``written`` (this solution's `write`) into ``folder`` (default:
        its CSV's): for a front, ``<stem>-front.png`` and ``<stem>-front-motion.png`` first,
        then the trajectory's (`plot`)."""
        from jerkplan.output.figures import front_source, write_figures

        source = written.result if self.front is None else front_source(written, self.front)
        target = None if folder is None else Path(folder)
        return _figures(
            write_figures(
                source, target, figures=figures, animate=animate, frames=frames, speed=speed
            )
        )


def _figures(report: PlotReport) -> Figures:
    return Figures(tuple(report.written), tuple(report.skipped))


def read_result(csv_path: str | Path) -> ResultData:
    """A result CSV written by jerkplan (and its result.json beside it, when present)."""
    from jerkplan.output.result_reader import read_result as _read_result

    return _read_result(Path(csv_path))


def plot(
    result: ResultData | str | Path,
    folder: str | Path | None = None,
    *,
    figures: bool = True,
    animate: bool = False,
    frames: int | None = None,
    speed: float = 1.0,
) -> Figures:
    """Draw a result's figures (and with ``animate`` its ``<stem>-motion.gif`` of ``frames``
    frames, playing ``speed`` times real time) into
    ``folder`` (default: its CSV's), as ``jerkplan plot``; ``result`` in memory
    (`WrittenResult.result`) or a CSV path (a front's ``<stem>-front.csv`` draws the front's
    figures too). A result that cannot feed the GIF raises
    InputError before any file is written."""
    from jerkplan.output.figures import read_source, write_figures

    target = None if folder is None else Path(folder)
    source = read_source(Path(result)) if isinstance(result, str | Path) else result
    return _figures(
        write_figures(source, target, figures=figures, animate=animate, frames=frames, speed=speed)
    )


def solve_settings(
    problem: Problem,
    *,
    seed: int | None = None,
    generations: int | None = None,
    population: int | None = None,
) -> GASettings:
    """The GA settings a `solve` with these overrides uses; a bad value is an InputError
    naming the option (``--population``)."""
    from pydantic import ValidationError

    options = SolveOptions(seed=seed, generations=generations, population=population)
    try:
        return effective_settings(problem, options)
    except ValidationError as exc:
        error = exc.errors(include_url=False)[0]
        name = str(error["loc"][0]) if error["loc"] else "option"
        message = str(error["msg"]).replace("Input should be", "expected")
        raise InputError(f"{message}, found {error.get('input')!r}", field=f"--{name}") from None


def generations_at_most(settings: GASettings, max_evaluations: int | None = None) -> int:
    """The most generations a search of ``settings`` can run (a progress bar's end)."""
    return most_generations(settings, max_evaluations)


def check_memory(
    problem: Problem,
    max_memory: str | None = None,
    *,
    population: int,
    polish: bool,
    bound: bool = True,
) -> None:
    """Refuse (InputError) a run whose estimated memory peak is over ``max_memory``
    (``"512MB"``, ``"8GB"``; default ``$JERKPLAN_MAX_MEMORY``, else 4 GB or half the
    machine's memory): a GA of ``population``, with or without the polish and the bound."""
    _check_memory(
        problem, budget_from(max_memory), population=population, polish=polish, bound=bound
    )


def solve(
    problem: Problem,
    *,
    seed: int | None = None,
    generations: int | None = None,
    population: int | None = None,
    polish: bool = True,
    force_search: bool = False,
    time_limit: float | None = None,
    max_evaluations: int | None = None,
    knots: str | Path | None = None,
    on_generation: OnGeneration | None = None,
    prove: bool = True,
) -> Solution:
    """Bound, search, polish and certify, as ``jerkplan solve``; None keeps the file's value.

    A problem with several objectives gives its Pareto front (`Solution.front`), the
    solution being its knee, as ``jerkplan solve`` writes it. ``time_limit`` (seconds) and
    ``max_evaluations`` stop the solve early (see `SolveOptions`); ``force_search`` runs the
    search even when the LP optimum is certified (and leaves it out of a front's seeds);
    ``knots``, a knots file (as for `evaluate`, or a result.json), warm-starts it.
    ``on_generation`` is called after every generation (`OnGeneration`). ``prove``: run the
    branch and bound beside the search where the rule allows (`jerkplan.planning.proving`),
    stopping it at ``proven-gap``; False runs none.
    """
    started = time.perf_counter()
    options = SolveOptions(
        seed=seed,
        generations=generations,
        population=population,
        polish=polish,
        force_search=force_search,
        time_limit=time_limit,
        max_evaluations=max_evaluations,
        knots=None if knots is None else load_knots(Path(knots), problem),
        prove=prove,
    )
    cache = JudgementCache(problem)
    outcome = _solve(problem, options, on_generation, cache)
    if outcome.time is not None:  # the problem at the written durations, judged afresh
        return Solution(
            outcome.time.problem, outcome.x, "solve", outcome, outcome.bound, started,
            proof=outcome.proof,
        )  # fmt: skip
    return Solution(
        problem, outcome.x, "solve", outcome, outcome.bound, started, judgements=cache,
        proof=outcome.proof,
    )  # fmt: skip


def solve_front(
    problem: Problem,
    *,
    seed: int | None = None,
    generations: int | None = None,
    population: int | None = None,
    polish: bool = True,
    force_search: bool = False,
    time_limit: float | None = None,
    max_evaluations: int | None = None,
    knots: str | Path | None = None,
    on_generation: OnGeneration | None = None,
    prove: bool = True,
) -> Front:
    """Deprecated since 0.3: ``solve(problem, ...).front``; kept for the 0.2 API (a sweep
    reads which options a front takes from this signature; ``prove`` is taken and changes
    nothing, as a front runs no tree)."""
    warnings.warn(
        "jerkplan.api.solve_front is deprecated: solve(problem) returns a problem's front "
        "as Solution.front (and its knee as the solution)",
        DeprecationWarning,
        stacklevel=2,
    )
    if not problem.has_front:
        raise ValueError("solve_front needs a problem with several objectives")
    front = solve(
        problem, seed=seed, generations=generations, population=population, polish=polish,
        force_search=force_search, time_limit=time_limit, max_evaluations=max_evaluations,
        knots=knots, on_generation=on_generation, prove=prove,
    ).front  # fmt: skip
    assert front is not None  # a problem with several objectives has a front
    return front


def evaluate(
    problem: Problem,
    knots: FloatArray | str | Path | None = None,
    *,
    front: Solution | str | Path | None = None,
    pick: int | None = None,
    durations: FloatArray | None = None,
) -> Solution:
    """Judge a knot set, as ``jerkplan evaluate``: an array of shape (D,) or a knots file;
    or point ``pick`` of a front (``evaluate --front FILE --pick K``): a solution with a
    front, or a front CSV written by `Solution.write` (``<stem>-front.csv``).

    With the ``time`` objective (the durations searched) the knots are judged at the
    durations they were planned at: a result.json's (its ``config.task.durations``), a
    jerk-time front point's (its total times the split), or ``durations`` (shape (m+1,),
    s) given with an array. A knots file that records other durations than the problem's
    fixed ones is an InputError naming its field."""
    started = time.perf_counter()
    if (knots is None) == (front is None) or (front is None) != (pick is None):
        raise ValueError("give knots, or front and pick")
    given = durations is not None
    if front is not None and pick is not None:
        x = _front_point(problem, front, pick)
        durations = front_durations(problem, front, pick) if durations is None else durations
    elif isinstance(knots, str | Path):
        x = load_knots(Path(knots), problem)
        durations = knot_durations(Path(knots), problem) if durations is None else durations
    else:
        x = np.asarray(knots, dtype=np.float64)
        if x.shape != (problem.spline.dimension,):
            raise ValueError(f"knots of shape {x.shape}, expected ({problem.spline.dimension},)")
    free = problem.free_durations
    if durations is None:
        if searches_time(problem):
            raise ValueError("the problem searches the durations: give the knots' durations")
        return Solution(problem, x, "evaluate", started=started)
    if free is None or (given and not searches_time(problem)):
        raise ValueError("the problem's durations are fixed: leave durations out")
    durations = np.asarray(durations, dtype=np.float64)
    check_free(durations, free)
    fixed = at_durations(problem, durations)
    block = evaluated_time(knot_time(fixed, x))
    return Solution(fixed, x, "evaluate", started=started, evaluated_time=block)


def front_durations(problem: Problem, front: Solution | str | Path, pick: int) -> FloatArray | None:
    """The durations (m+1,), s, of point ``pick`` of a jerk-time front (its total times
    the front's split), or None for a front at fixed durations."""
    if isinstance(front, Solution):
        if front.front is None or TIME_OBJECTIVE not in front.front.kinds:
            return None
        block = front.time_info
        if block is None:
            raise ValueError("the jerk-time front has no time block (its split)")
        total = front.front.objectives[pick, front.front.kinds.index(TIME_OBJECTIVE)]
        return float(total) * np.asarray(block.fractions, dtype=np.float64)
    if not searches_time(problem):
        return None
    from jerkplan.output.front_durations import front_point_durations

    return front_point_durations(Path(front), problem, pick)


def _front_point(problem: Problem, front: Solution | str | Path, pick: int) -> FloatArray:
    """The knots of point ``pick`` of ``front``, shape (D,); InputError naming ``--pick``
    when there is no such point."""
    if isinstance(front, Solution):
        if front.front is None:
            raise ValueError("the solution has no front")
        points = front.front.x
        if not 0 <= pick < points.shape[0]:
            raise InputError(
                f"expected a point 0..{points.shape[0] - 1} of the front, found {pick}",
                field="--pick",
            )
        return np.asarray(points[pick])
    from jerkplan.output.front import pick_knots

    return pick_knots(Path(front), problem, pick)


def lower_bound(problem: Problem) -> KinematicBound:
    """The certified kinematic lower bound, as ``jerkplan bound``."""
    return kinematic_bound(problem)


def prove_bound(
    problem: Problem,
    incumbent: Solution,
    tolerance: float = DEFAULT_TOLERANCE,
    max_nodes: int = DEFAULT_NODES,
) -> Proof:
    """Branch and bound against a feasible ``incumbent`` (``jerkplan bound --branch``): a
    lower bound that sees the torque limits (`jerkplan.bound.branch`).

    Raises:
        ValueError: the incumbent is not feasible, or the objective is not an LP one.
    """
    from jerkplan.bound.proof import prove

    if incumbent.status != "feasible":
        raise ValueError("the incumbent of a branch and bound must meet every limit")
    return prove(problem, incumbent.objective, tolerance, max_nodes)


def prove(
    solution: Solution,
    tolerance: float = DEFAULT_TOLERANCE,
    max_nodes: int = DEFAULT_NODES,
) -> Solution:
    """``solution`` with the branch and bound's proof against it (``solve --prove``), or
    unchanged when it is not feasible or its objective is not an LP one (no tree)."""
    if solution.front is not None or solution.status != "feasible":
        return solution
    if solution.problem.minimised not in ("segment-peak-sum", "peak"):
        return solution
    proof = prove_bound(solution.problem, solution, tolerance, max_nodes)
    return replace(solution, proof=proof)


def proof_document(proof: Proof) -> dict[str, Any]:
    """The ``proof`` block of ``bound --branch --json``: bound, gap, tolerance, nodes, ..."""
    from jerkplan.bound.proof import proof_document as document

    return document(proof)


def describe_robot(name: str) -> RobotDescription:
    """A robot of `list_robots` (or a URDF path) as ``jerkplan robots NAME`` shows it: joints
    with the URDF's limits, links, the default end effector, mass."""
    return _describe_robot(name)


def shortest_duration(problem: Problem) -> ShortestDuration:
    """The shortest total duration at which the kinematic limits can be met, the split of
    the durations kept, bracketed by bisection (``jerkplan bound --shortest``)."""
    return _shortest_duration(problem)


def bound_solution(problem: Problem, bound: KinematicBound, started: float) -> Solution:
    """The bound's knots as a solution to write (``bound -o``); ``bound.x`` must be set."""
    assert bound.x is not None
    return Solution(problem, bound.x, "bound", bound=bound, started=started)


def schema_text(name: SchemaName) -> str:
    """The JSON Schema of ``problem`` (the problem file) or ``result`` (result.json), as text."""
    from jerkplan.output.json_schemas import schema_text as _schema_text

    return _schema_text(name)


def export_result(
    result: str | Path, format: str, output: str | Path | None = None, rate: float = 100.0
) -> Exported:
    """Export a written result, as ``jerkplan export``: ``ros2``, ``ros2-goal``, ``moveit``
    (points every 1 / ``rate`` s), ``coefficients`` or ``mat``. ``result`` is the trajectory
    CSV (its result.json beside it); the file goes to ``output`` or beside the CSV."""
    return _export_result(Path(result), format, None if output is None else Path(output), rate)


def view(result: str | Path, output: str | Path | None = None) -> Path:
    """Write the 3-D viewer page of a written result, as ``jerkplan view``: one self-contained
    HTML file (three.js and the motion inside) that plays the motion in a browser. ``result``
    is the trajectory CSV (its result.json beside it); the page goes to ``output`` or to
    ``<stem>-motion.html`` beside the CSV. Returns the page's path."""
    from jerkplan.output.viewer import write_viewer

    return write_viewer(Path(result), None if output is None else Path(output))
