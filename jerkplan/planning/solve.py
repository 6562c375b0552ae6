"""``jerkplan solve``: bound, restore, search, polish, certify — without any terminal.

The pipeline (docs/method.md, "Pipeline"):

1. the kinematic LP bound; if its optimum meets every limit it is the certified global
   optimum and is returned at once (stop ``certified``);
2. the *start*: the warm-start knots (``SolveOptions.knots``) or else the LP optimum, made
   feasible by `restore_feasibility` and polished (`polish`); if that is within
   ``ga.target_gap`` of the bound, the search is not needed (stop ``target-gap``);
3. the GA, its initial population seeded with the polished start, the restored point, the
   LP optimum, the warm-start knots and the baseline; it stops on the first rule that fires:
   ``proven-gap`` (the branch and bound, resumed every few generations where the problem
   allows one, `jerkplan.planning.proving`, proved the incumbent within its tolerance),
   ``stall``, ``target`` / ``target-gap``, ``time-limit``, ``max-evaluations`` or its
   ``generations``;
4. the polish of the GA's best, when it beats the incumbent.

Every step's point is judged exactly; the answer is the best feasible point seen (the least
violating one if none is feasible). Every trajectory whose motion is computed counts as an
evaluation, the polish's and the restoration's included. ``force_search`` runs the search as
if no bound were known: no certified shortcut, no LP start or seed, no target gap.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from jerkplan.bound.branch import Proof
from jerkplan.bound.lp import KinematicBound, kinematic_bound
from jerkplan.bound.lp import certified as meets_every_limit
from jerkplan.ga import GASettings, GenerationRecord, SearchResult, run_ga
from jerkplan.ga.termination import ProvenGap, Termination
from jerkplan.ga.types import Evaluation
from jerkplan.limits import (
    FEASIBILITY_TOLERANCE,
    LIMIT_KINDS,
    JudgementCache,
    LimitSet,
    Peaks,
    Report,
)
from jerkplan.local import Budget, PolishResult, RestoreResult, polish, restore_feasibility
from jerkplan.planning.fitness import ProblemFitness
from jerkplan.planning.infeasible import BrokenLimit
from jerkplan.planning.objectives import ObjectivesFitness
from jerkplan.planning.outcome import Incumbent, SolveOutcome
from jerkplan.planning.proving import EVERY, InterleavedProof, skip_reason
from jerkplan.planning.reach import reach_start
from jerkplan.problem.model import FloatArray, Problem
from jerkplan.trajectory.baseline import baseline_knots
from jerkplan.trajectory.objectives import JERK_OBJECTIVES, objective_values


@dataclass(frozen=True)
class SolveOptions:
    """Command-line overrides of the problem file; None keeps the file's value."""

    seed: int | None = None
    generations: int | None = None
    population: int | None = None
    polish: bool = True
    force_search: bool = False
    """Search as if no bound were known: run the GA even when the LP optimum meets every
    limit (it is then still the answer), without the LP start, seed or target gap."""
    time_limit: float | None = None
    """Seconds from the start of the solve after which no new step (GA generation, polish
    iteration) starts; the one stop rule whose result depends on the machine."""
    max_evaluations: int | None = None
    """Trajectory evaluations (every motion computed, polish included) the solve may spend."""
    knots: FloatArray | None = field(default=None, compare=False)
    """Warm start, shape (D,): knots to restore, polish and seed the GA with (a knots file)."""
    prove: bool = True
    """Run the branch and bound beside the search where `proving.skip_reason` allows it, and
    stop the search once it proves the incumbent within its tolerance (``proven-gap``);
    False: no tree, the stop rules as before."""


def effective_settings(problem: Problem, options: SolveOptions) -> GASettings:
    """The problem's GA settings with the command-line overrides applied and re-validated."""
    overrides = {
        key: value
        for key, value in (
            ("seed", options.seed),
            ("generations", options.generations),
            ("population", options.population),
        )
        if value is not None
    }
    if not overrides:
        return problem.ga
    return GASettings.model_validate({**problem.ga.resolved(), **overrides})


class ObjectiveColumn:
    """One objective of an `ObjectivesFitness` as a single-objective GA fitness:
    X (P, D) -> `Evaluation` (objective (P,), violations (P, K)), counting what it evaluates."""

    def __init__(self, fitness: ObjectivesFitness, column: int = 0) -> None:
        self.fitness = fitness
        self.column = column

    @property
    def evaluations(self) -> int:
        return self.fitness.evaluations

    def __call__(self, X: FloatArray) -> Evaluation:
        ev = self.fitness(X)
        return Evaluation(objectives=ev.objectives[:, self.column], violation=ev.violation)


def _fitness(problem: Problem) -> ProblemFitness | ObjectiveColumn:
    """The GA's fitness of `Problem.minimised`: `ProblemFitness` for a jerk objective, else
    that objective's column of an `ObjectivesFitness` (limits and peaks at ``screen``)."""
    if problem.minimised in JERK_OBJECTIVES:
        return ProblemFitness(problem)
    return ObjectiveColumn(ObjectivesFitness(problem, (problem.minimised,)))


class _Tracker:
    """Counts evaluations, keeps the best point seen (feasible first) and its history."""

    def __init__(
        self, problem: Problem, fitness: ProblemFitness | ObjectiveColumn, started: float
    ) -> None:
        self.problem = problem
        self.fitness = fitness
        self.started = started
        self.local_evaluations = 1  # the certification check of the LP optimum
        self.best: tuple[FloatArray, float, float, str] | None = None
        self.trace: list[Incumbent] = []
        # an objective that is not a jerk kind is judged with its peaks located
        self.exact = (
            None
            if isinstance(fitness, ProblemFitness)
            else ObjectivesFitness(problem, (problem.minimised,), Peaks())
        )

    @property
    def evaluations(self) -> int:
        return self.fitness.evaluations + self.local_evaluations

    def offer(self, x: FloatArray, source: str, violation: float | None = None) -> None:
        """Judge ``x`` (shape (D,)) exactly and keep it if it beats the best so far."""
        if self.exact is not None:
            judged = self.exact(x[None, :])
            objective = float(judged.objectives[0, 0])
            if violation is None:
                self.local_evaluations += 1
                violation = float(judged.violation.max(initial=0.0))
        else:
            assert isinstance(self.fitness, ProblemFitness)
            objective = float(
                objective_values(self.problem.spline, x[None, :], self.problem.objective)[0]
            )
            if violation is None:
                limits = self.fitness.limits
                self.local_evaluations += 1
                motion = limits.motion(x[None, :], self.fitness.data)
                violation = float(limits.violations(motion).max(initial=0.0))
        violation = 0.0 if violation <= FEASIBILITY_TOLERANCE else violation
        if self.best is not None:
            _, best_objective, best_violation, _ = self.best
            if (violation, objective) >= (best_violation, best_objective):
                return
        self.best = (np.asarray(x, dtype=np.float64).copy(), objective, violation, source)
        self.note(objective, violation, source)

    def note(
        self, objective: float, violation: float, source: str, evaluations: int | None = None
    ) -> None:
        """Add an improvement to the trace (the GA's generation by generation, the polish's
        step by step), with the evaluations spent (default: so far)."""
        if self.trace and (violation, objective) >= (
            self.trace[-1].violation,
            self.trace[-1].objective,
        ):
            return
        seconds = time.perf_counter() - self.started
        spent = self.evaluations if evaluations is None else evaluations
        self.trace.append(Incumbent(spent, seconds, objective, violation, source))

    def polish_progress(self) -> Callable[[float, int], None]:
        """An ``on_improvement`` for a polish starting now: traces its steps as they come."""
        base = self.evaluations

        def step(objective: float, evaluations: int) -> None:
            self.note(objective, 0.0, "polish", base + evaluations)

        return step

    def watch(
        self, on_generation: Callable[[GenerationRecord], None] | None
    ) -> Callable[[GenerationRecord], None]:
        """An ``on_generation`` that also traces the GA's progress, then calls the caller's."""

        def progress(stats: GenerationRecord) -> None:
            violation = stats.best_violation if stats.best_violation > 0.0 else 0.0
            self.note(stats.best_objective, violation, "ga")
            if on_generation is not None:
                on_generation(stats)

        return progress

    def remaining(self, options: SolveOptions) -> Budget:
        """What the next local step may spend."""
        left = None
        if options.max_evaluations is not None:
            left = max(options.max_evaluations - self.evaluations, 0)
        deadline = None if options.time_limit is None else self.started + options.time_limit
        return Budget(deadline=deadline, evaluations=left)

    def spent(self, options: SolveOptions) -> str | None:
        """The budget rule that has fired, if any."""
        if options.max_evaluations is not None and self.evaluations >= options.max_evaluations:
            return "max-evaluations"
        if (
            options.time_limit is not None
            and time.perf_counter() >= self.started + options.time_limit
        ):
            return "time-limit"
        return None


_POLISH_GAIN = 1e-9
"""Relative gain of the GA's best over the polished start below which it is not polished again
(it sits in the same vertex, to round-off)."""


def solve_problem(
    problem: Problem,
    options: SolveOptions,
    on_generation: Callable[[GenerationRecord], None] | None = None,
    cache: JudgementCache | None = None,
) -> SolveOutcome:
    """Bound; unless the LP optimum meets every limit, restore, search and polish (module doc).

    ``cache``: the run's cold judgements, shared by its certificate, restoration and polish
    (a fresh one if None; a caller that judges the answer afterwards passes its own).
    """
    started = time.perf_counter()
    cache = JudgementCache(problem) if cache is None else cache
    settings = effective_settings(problem, options)
    fitness = _fitness(problem)
    tracker = _Tracker(problem, fitness, started)
    # the LP bounds, and the polish minimises, the jerk objectives only
    jerk = problem.minimised in JERK_OBJECTIVES
    polishing = options.polish and jerk
    baseline = np.clip(baseline_knots(problem.spline), problem.search_lower, problem.search_upper)

    def outcome(
        bound: KinematicBound,
        stop_reason: str,
        *,
        ga: SearchResult | None = None,
        polished: PolishResult | None = None,
        start: PolishResult | None = None,
        restoration: RestoreResult | None = None,
        interrupted: bool = False,
        certified: bool = False,
    ) -> SolveOutcome:
        if tracker.best is None:
            tracker.offer(baseline, "baseline")
        assert tracker.best is not None
        x, _, _, source = tracker.best
        if certified and bound.x is not None:
            x, source = bound.x, "lower-bound"
        proof: Proof | None = None
        if prover is not None and tracker.best[2] == 0.0 and not certified:
            proof = prover.proof(tracker.best[1])
        return SolveOutcome(
            x=x,
            settings=settings,
            ga=ga,
            bound=bound,
            polished=polished,
            certified=certified,
            interrupted=interrupted,
            source=source,
            evaluations=tracker.evaluations,
            stop_reason="interrupted" if interrupted else stop_reason,
            restoration=restoration,
            start=start,
            trace=tuple(tracker.trace),
            proof=proof,
            proof_skipped=None if proof is not None else skipped,
            proof_seconds=None
            if prover is None or prover.proven_at is None
            else prover.proven_at - started,
        )

    prover: InterleavedProof | None = None
    skipped: str | None = None
    try:
        bound = (
            kinematic_bound(problem)
            if jerk
            else KinematicBound(
                "unsupported",
                None,
                None,
                f"no lower bound of {problem.minimised}: the LP bounds the jerk objectives",
            )
        )
    except KeyboardInterrupt:
        unsolved = KinematicBound("unsupported", None, None, "interrupted before it was solved")
        tracker.local_evaluations = 0
        return outcome(unsolved, "interrupted", interrupted=True)
    if bound.status == "infeasible":
        tracker.local_evaluations = 0
        return outcome(bound, "kinematically-infeasible")
    if not jerk:
        tracker.local_evaluations = 0  # no LP optimum to check
    # The LP optimum is below every feasible trajectory; if it is feasible itself, it is the
    # global optimum and nothing can beat it: no search needed.
    certified = meets_every_limit(problem, bound, cache)
    if certified and bound.x is not None and not options.force_search:
        tracker.offer(bound.x, "lower-bound", violation=0.0)
        return outcome(bound, "certified", certified=True)
    use_bound = not options.force_search and bound.x is not None and bound.value is not None
    if options.prove:
        skipped = "--force-search: no bound is used" if options.force_search else None
        skipped = skip_reason(problem) if skipped is None else skipped
        if skipped is None:

            def known() -> float | None:
                best = tracker.best
                return best[1] if best is not None and best[2] == 0.0 else None

            prover = InterleavedProof(problem, known)
    target = settings.target
    if use_bound and settings.target_gap is not None and bound.value is not None:
        gap_target = bound.value * (1.0 + settings.target_gap) if bound.value > 0 else 0.0
        target = gap_target if target is None else min(target, gap_target)

    def reached(value: float) -> bool:
        return target is not None and value <= target

    def target_reason() -> str:
        gap_fired = settings.target is None or (target is not None and target < settings.target)
        return "target-gap" if use_bound and gap_fired else "target"

    # -- 2. the start: warm-start knots, else the LP optimum; restored, then polished ----------
    seeds: list[FloatArray] = []
    start: PolishResult | None = None
    restoration: RestoreResult | None = None
    origin = "knots" if options.knots is not None else "lower-bound"
    x_start = options.knots if options.knots is not None else (bound.x if use_bound else None)
    if options.knots is None and (problem.spline.free_goal or problem.via_poses):
        # an end-effector target's relaxed LP ignores it: start near the target instead
        aimed = reach_start(problem, tracker.remaining(options), cache)
        if aimed is not None:
            x_start, origin = aimed.x, "reach-start"
            tracker.local_evaluations += aimed.evaluations
    try:
        if x_start is not None:
            x_start = np.clip(
                np.asarray(x_start, dtype=np.float64), problem.search_lower, problem.search_upper
            )
            tracker.offer(x_start, origin)
            if polishing:
                start = polish(
                    problem,
                    x_start,
                    budget=tracker.remaining(options),
                    on_improvement=tracker.polish_progress(),
                    cache=cache,
                )
                tracker.local_evaluations += start.evaluations
                restoration = start.restoration
                if restoration is not None:
                    tracker.offer(restoration.x, "restored", restoration.violation_after)
                    seeds.append(restoration.x)
                if start.feasible:
                    tracker.offer(start.x, "polish", 0.0)
                    seeds.insert(0, start.x)
            else:
                restoration = restore_feasibility(
                    problem, x_start, budget=tracker.remaining(options), cache=cache
                )
                tracker.local_evaluations += restoration.evaluations
                tracker.offer(restoration.x, "restored", restoration.violation_after)
                seeds.append(restoration.x)
            seeds.append(x_start)
        if use_bound and bound.x is not None and options.knots is not None:
            seeds.append(bound.x)
    except KeyboardInterrupt:
        return outcome(bound, "interrupted", start=start, restoration=restoration, interrupted=True)
    seeds.append(baseline)
    if tracker.best is not None and tracker.best[2] == 0.0 and reached(tracker.best[1]):
        return outcome(bound, target_reason(), polished=start, start=start, restoration=restoration)
    fired = tracker.spent(options)
    if fired is None and not tracker.remaining(options).allows(0, settings.population):
        fired = "max-evaluations"  # not even the GA's initial population fits in what is left
    if fired is not None:
        return outcome(bound, fired, polished=start, start=start, restoration=restoration)

    # -- 3. the GA, seeded ------------------------------------------------------------------------
    ga_settings = (
        settings if target == settings.target else settings.model_copy(update={"target": target})
    )
    initial = np.unique(np.asarray(seeds[: settings.population]), axis=0)
    budget = tracker.remaining(options)
    termination = _termination(ga_settings, budget, fitness.evaluations, prover)
    try:
        result = run_ga(
            fitness,
            problem.search_lower,
            problem.search_upper,
            ga_settings,
            seed=settings.seed,
            initial=initial,
            on_generation=tracker.watch(on_generation),
            deadline=budget.deadline,
            max_evaluations=None
            if budget.evaluations is None
            else fitness.evaluations + budget.evaluations,
            termination=termination,
        )
    except KeyboardInterrupt:  # before the first population was judged: nothing better yet
        return outcome(
            bound,
            "interrupted",
            polished=start,
            start=start,
            restoration=restoration,
            interrupted=True,
        )
    interrupted = result.stop_reason == "interrupted"
    stop_reason = target_reason() if result.stop_reason == "target" else str(result.stop_reason)
    ga_violation = float(result.best_violation.sum()) if result.best_violation.size else 0.0
    tracker.offer(
        result.best_x,
        "ga",
        0.0 if result.feasible else max(ga_violation, 2 * FEASIBILITY_TOLERANCE),
    )

    # -- 4. the polish of the GA's best, when it is the incumbent ------------------------------
    polished = start
    assert tracker.best is not None
    ga_improved = tracker.best[3] == "ga" and (
        start is None
        or not start.feasible
        or start.objective_after - tracker.best[1] > _POLISH_GAIN * abs(start.objective_after)
    )
    if polishing and not interrupted and ga_improved and tracker.spent(options) is None:
        try:
            final = polish(
                problem,
                result.best_x,
                budget=tracker.remaining(options),
                on_improvement=tracker.polish_progress(),
                cache=cache,
            )
        except KeyboardInterrupt:
            interrupted = True
        else:
            tracker.local_evaluations += final.evaluations
            polished = final
            if final.feasible:
                tracker.offer(final.x, "polish", 0.0)
    certified = certified and not interrupted
    return outcome(
        bound,
        stop_reason,
        ga=result,
        polished=polished,
        start=start,
        restoration=restoration,
        interrupted=interrupted,
        certified=certified,
    )


def _termination(
    settings: GASettings, budget: Budget, spent: int, prover: InterleavedProof | None
) -> Termination | None:
    """The GA's stop rules: its settings', with ``proven-gap`` after the target when a tree
    runs beside it (None: `run_ga`'s own, the same rules without it)."""
    if prover is None:
        return None
    rules = Termination.of(
        settings,
        objectives=1,
        deadline=budget.deadline,
        max_evaluations=None if budget.evaluations is None else spent + budget.evaluations,
    ).criteria
    at = 1 if settings.target is not None else 0
    proven = ProvenGap(prover.advance, EVERY)
    return Termination((*rules[:at], proven, *rules[at:]))


def infeasibility(
    problem: Problem, x: FloatArray, cache: JudgementCache | None = None
) -> list[BrokenLimit]:
    """The limits ``x`` (shape (D,)) breaks, worst first: kind, normalised violation, excess.

    ``excess`` is the worst sampled value beyond the limit, in the limit's unit. ``cache``:
    the run's cold judgements (the report's judgement of ``x`` is the same).
    """
    limit_set = LimitSet(problem, Report())
    motion = limit_set.motion(np.asarray(x)[None, :], limit_set.create_data(cache))
    violations = limit_set.violations(motion)[0]
    margins = limit_set.margins(motion)[0]
    broken = [
        BrokenLimit(kind, limit.quantity, float(violation), float(-margin), limit.unit)
        for kind, limit, violation, margin in zip(
            LIMIT_KINDS, limit_set.limits, violations, margins, strict=True
        )
        if violation > FEASIBILITY_TOLERANCE
    ]
    return sorted(broken, key=lambda entry: -entry.violation)
