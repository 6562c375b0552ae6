"""Speed to the optimum, every number in one run: ``python -m bench.bench_speed``.

On each task, for each method and seed (20 by default), from the start of the method (after
loading the problem) the incumbent is followed: the best point so far that is feasible under
jerkplan's rule (every normalised violation <= 1e-9, `ProblemFitness`). Every trajectory whose
motion (and dynamics) is computed counts as an evaluation, the polish's and the
restoration's included. "Best known" is the best feasible objective any method reached on the
task in this run; a method reaches "1 %" / "0.1 %" when its incumbent is within that of it.

Methods, all on the same `ProblemFitness` and the same evaluation budget (the task's
``ga`` population x generations):

- ``solve``: `solve_problem` as shipped (LP bound, restoration and polish of the LP optimum,
  seeded GA with its stop rules, polish of the GA's best); its incumbent trace.
- ``ga``: the GA engine alone, `run_ga` with the task's settings (the ``default`` preset:
  L-SHADE's adaptation, Tanabe and Fukunaga 2014, on a fixed population), the baseline in
  its initial population, no LP seed, no polish.
- ``ga-de``: the same with the ``default`` preset's recombination before L-SHADE's
  (DE/current-to-pbest/1/bin, F uniform in [0.4, 1.0], CR 0.95, on tournament-chosen targets).
- ``ga-shade``: the same with SHADE's recombination (``crossover: shade``, Tanabe and
  Fukunaga 2013, registered by bench/operators.py) on permutation selection and parent
  replacement, as published.
- ``ga-cma``: the GA engine alone with the ``cma`` preset (``crossover: cma``, CMA-ES as
  in Hansen's 2016 tutorial, Table 1's parameters, inside the engine: offspring ranked by
  Deb's feasibility rules, ``replacement: plus`` with elitism 1 keeping the incumbent), its
  population (= lambda, the offspring per generation) set to 2 D and its generations to
  spend the task's budget; same baseline start, no LP seed, no polish. 2 D is the measured
  choice (docs/operators.md, "CMA-ES"): CMA-ES's own 4 + 3 ln D (10 at D = 8, 13 at D = 24)
  was as fast on the paper task but ended 3-15 % above the best known at D = 24 and 28.
- ``cma``: CMA-ES (pycma) in the unit box mapped onto the search box, from the baseline with
  sigma 0.3, IPOP restarts (population doubled, random start) while budget remains, on
  objective + 1000 * total normalised violation; each generation is one fitness call.
- ``de``: scipy's ``differential_evolution`` (its defaults: best1bin, population 15 D,
  Latin hypercube start, tol 0.01) on the same penalised objective, vectorised
  (``updating="deferred"``), no final L-BFGS-B polish, ``maxiter`` set by the budget.

Tasks: the paper task (configs/planar2dof.yaml, D = 8, joint-1 torque binding), a UR5 on a
light spacecraft (bench/tasks/ur5-light.yaml, D = 24) and a Panda on a light spacecraft
(bench/tasks/panda-light.yaml, D = 28); on both, the LP optimum breaks the base-moment and
attitude limits (checked and printed).

The commands' wall times (``jerkplan solve`` against ``jerkplan bound`` on the demo and on
the example configs whose LP optimum meets every limit) are `bench.bench_cli`'s.

Runs go through a pool of 2 worker processes (one BLAS thread each); times are in-process
wall times, so a loaded machine slows every method alike (``uptime`` is printed).
``--seeds N`` and ``--tasks`` shorten a run; ``--quick`` is 3 seeds. ``--best-known
TASK=VALUE`` supplies a best known reached elsewhere (solve's optimum from an earlier run),
so that ``--methods ga cma`` is judged against it rather than against the better of the two.
"""

from __future__ import annotations

import os

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import multiprocessing  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from functools import cache  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from bench import operators, store  # noqa: E402
from jerkplan.bound.lp import kinematic_bound  # noqa: E402
from jerkplan.ga import Evaluation, GASettings, run_ga  # noqa: E402
from jerkplan.ga.presets import PRESETS  # noqa: E402
from jerkplan.limits import LIMIT_KINDS, LimitSet, Peaks  # noqa: E402
from jerkplan.planning.fitness import ProblemFitness  # noqa: E402
from jerkplan.planning.solve import SolveOptions, solve_problem  # noqa: E402
from jerkplan.problem.loader import load_problem  # noqa: E402
from jerkplan.problem.model import FloatArray, Problem  # noqa: E402
from jerkplan.problem.overrides import parse_overrides  # noqa: E402
from jerkplan.trajectory.baseline import baseline_knots  # noqa: E402

operators.register()  # shade, shuffled-tournament, dominance-tournament

ROOT = Path(__file__).resolve().parent.parent
TASKS: dict[str, Path] = {
    "paper": ROOT / "configs" / "planar2dof.yaml",
    "ur5-light": ROOT / "bench" / "tasks" / "ur5-light.yaml",
    "panda-light": ROOT / "bench" / "tasks" / "panda-light.yaml",
}
METHODS = ("solve", "ga", "ga-de", "ga-shade", "ga-cma", "cma", "de")
PREVIOUS_DEFAULT: dict[str, Any] = {
    "selection": {"name": "tournament", "size": 2},
    "crossover": {"name": "de", "f": 0.7, "f_spread": 0.3, "cr": 0.95, "p": 0.1},
}
"""The ``default`` preset's selection and recombination before L-SHADE's (method ``ga-de``)."""
TARGETS = (0.01, 0.001)
PENALTY_WEIGHT = 1e3
"""CMA-ES's and DE's fitness: objective + PENALTY_WEIGHT * sum of the normalised violations."""

Point = tuple[float, int, float]
"""(seconds since the method started, evaluations spent, feasible objective)."""


GENERATIONS: int | None = None
"""``--generations``: every task's ``ga.generations`` instead of its file's (set before the
workers fork, so they inherit it)."""


@cache
def _problem(task: str) -> Problem:
    texts = () if GENERATIONS is None else (f"ga.generations={GENERATIONS}",)
    return load_problem(TASKS[task], parse_overrides(texts))


class Recorder:
    """`ProblemFitness` that records every improvement of the best feasible objective."""

    def __init__(self, problem: Problem) -> None:
        self.fitness = ProblemFitness(problem)
        self.started = time.perf_counter()
        self.best = float("inf")
        self.trace: list[Point] = []

    @property
    def evaluations(self) -> int:
        return self.fitness.evaluations

    def __call__(self, X: FloatArray) -> Evaluation:
        evaluation = self.fitness(X)
        feasible = ~np.any(evaluation.violation > 0.0, axis=1)  # ProblemFitness zeroes <= 1e-9
        if feasible.any():
            value = float(evaluation.objective[feasible].min())
            if value < self.best:
                self.best = value
                elapsed = time.perf_counter() - self.started
                self.trace.append((elapsed, self.evaluations, value))
        return evaluation

    def penalised(self, X: FloatArray) -> FloatArray:
        """objective + PENALTY_WEIGHT * total violation of X (P, D), shape (P,)."""
        evaluation = self(X)
        total = evaluation.violation.sum(axis=1)
        return np.asarray(evaluation.objective + PENALTY_WEIGHT * total)


def _solve(task: str, seed: int) -> dict[str, Any]:
    problem = _problem(task)
    started = time.perf_counter()
    outcome = solve_problem(problem, SolveOptions(seed=seed))
    wall = time.perf_counter() - started
    trace = [(i.seconds, i.evaluations, i.objective) for i in outcome.trace if i.violation == 0.0]
    proof = outcome.proof
    return {
        "trace": trace,
        "evaluations": outcome.evaluations,
        "seconds": outcome.trace[-1].seconds if outcome.trace else 0.0,
        "stop": outcome.stop_reason,
        "wall": wall,
        "proof_seconds": outcome.proof_seconds,
        "proof": None
        if proof is None
        else {"gap": proof.gap, "nodes": proof.nodes, "proven": proof.proven},
    }


def _ga_with(task: str, seed: int, overrides: dict[str, Any]) -> dict[str, Any]:
    """The GA engine alone on the task's settings with ``overrides``: baseline, no LP, no polish."""
    problem = _problem(task)
    settings = GASettings.model_validate({**problem.ga.resolved(), **overrides})
    recorder = Recorder(problem)
    result = run_ga(
        recorder,
        problem.search_lower,
        problem.search_upper,
        settings,
        seed=seed,
        initial=baseline_knots(problem.spline)[None, :],
    )
    return {
        "trace": recorder.trace,
        "evaluations": recorder.evaluations,
        "seconds": time.perf_counter() - recorder.started,
        "stop": result.stop_reason,
    }


def _ga(task: str, seed: int) -> dict[str, Any]:
    """The GA engine with the task's settings (the ``default`` preset's L-SHADE adaptation)."""
    return _ga_with(task, seed, {})


def _ga_shade(task: str, seed: int) -> dict[str, Any]:
    """The GA engine with SHADE as published: permutation selection, parent replacement."""
    return _ga_with(
        task,
        seed,
        {
            "crossover": {"name": "shade"},
            "selection": {"name": "permutation"},
            "replacement": "parent",
        },
    )


def _ga_de(task: str, seed: int) -> dict[str, Any]:
    """The GA engine with the ``default`` preset's recombination before L-SHADE (fixed DE)."""
    return _ga_with(task, seed, PREVIOUS_DEFAULT)


def cma_lambda(dimension: int) -> int:
    """Method ``ga-cma``'s population = lambda (offspring per generation): 2 D."""
    return 2 * dimension


def cma_engine_settings(problem: Problem) -> dict[str, Any]:
    """GA settings of method ``ga-cma`` on ``problem``: the ``cma`` preset, lambda = 2 D,
    generations spending the problem's budget (population x generations of its file)."""
    lam = cma_lambda(problem.spline.dimension)
    generations = (problem.ga.budget - lam) // lam + 1
    return {**PRESETS["cma"], "preset": "cma", "population": lam, "generations": generations}


def _ga_cma(task: str, seed: int) -> dict[str, Any]:
    """The GA engine with the ``cma`` preset, lambda = 2 D, generations spending the budget."""
    return _ga_with(task, seed, cma_engine_settings(_problem(task)))


def _cma(task: str, seed: int) -> dict[str, Any]:
    import cma

    problem = _problem(task)
    budget = problem.ga.budget
    lower, upper = problem.search_lower, problem.search_upper
    width = upper - lower
    dimension = int(lower.shape[0])
    recorder = Recorder(problem)
    rng = np.random.default_rng(seed)
    z0: FloatArray = np.clip((baseline_knots(problem.spline) - lower) / width, 0.0, 1.0)
    popsize = 4 + int(3 * np.log(dimension))
    restarts = 0
    while recorder.evaluations + popsize <= budget:
        es = cma.CMAEvolutionStrategy(
            z0,
            0.3,
            {
                "bounds": [0.0, 1.0],
                "popsize": popsize,
                "seed": seed * 1000 + restarts,
                "verbose": -9,
            },
        )
        while not es.stop() and recorder.evaluations + es.popsize <= budget:
            Z = np.asarray(es.ask(), dtype=np.float64)
            es.tell(list(Z), list(recorder.penalised(lower + Z * width)))
        restarts += 1
        popsize *= 2
        z0 = rng.uniform(0.0, 1.0, size=dimension)
    return {
        "trace": recorder.trace,
        "evaluations": recorder.evaluations,
        "seconds": time.perf_counter() - recorder.started,
        "stop": f"{restarts - 1} restarts",
    }


def _de(task: str, seed: int) -> dict[str, Any]:
    from scipy.optimize import differential_evolution

    problem = _problem(task)
    budget = problem.ga.budget
    lower, upper = problem.search_lower, problem.search_upper
    width = upper - lower
    dimension = int(lower.shape[0])
    recorder = Recorder(problem)
    population = 15 * dimension
    result = differential_evolution(
        lambda Z: recorder.penalised(lower + np.asarray(Z).T * width),
        [(0.0, 1.0)] * dimension,
        maxiter=max(budget // population - 1, 1),
        seed=seed,
        polish=False,
        vectorized=True,
        updating="deferred",
    )
    return {
        "trace": recorder.trace,
        "evaluations": recorder.evaluations,
        "seconds": time.perf_counter() - recorder.started,
        "stop": "converged" if result.success else "maxiter",
    }


RUNNERS = {
    "solve": _solve,
    "ga": _ga,
    "ga-de": _ga_de,
    "ga-shade": _ga_shade,
    "ga-cma": _ga_cma,
    "cma": _cma,
    "de": _de,
}
Job = tuple[str, str, int]


def run_job(job: Job) -> tuple[Job, dict[str, Any]]:
    task, method, seed = job
    return job, RUNNERS[method](task, seed)


@dataclass(frozen=True)
class Reach:
    """When one run first came within a target of the best known: seconds and evaluations."""

    seconds: float
    evaluations: int


def _reach(trace: list[Point], level: float) -> Reach | None:
    for seconds, evaluations, value in trace:
        if value <= level:
            return Reach(seconds, evaluations)
    return None


def _median(values: list[float]) -> float:
    return float(statistics.median(values)) if values else float("inf")


def _fmt(value: float, digits: int = 3) -> str:
    """``value`` to ``digits`` significant digits (thousands separated); "-" if not finite."""
    if not np.isfinite(value):
        return "-"
    if abs(value) >= 1000:
        return f"{value:,.0f}"
    return f"{value:.{digits}g}"


def _ratio(value: float, cma: float) -> str:
    """``value / cma`` of two medians; ``CMA-ES median never`` when only the method's median
    reached the target (CMA-ES's median, over seeds that never reach it counted as infinite,
    is infinite: a ratio to it would print as a misleading 0; some of its seeds may reach it)."""
    if not np.isfinite(value):
        return "-"
    if not np.isfinite(cma):
        return "CMA-ES median never"
    return _fmt(value / cma, 2)


def _lp_breaks(task: str) -> str:
    """Which limits the task's LP optimum breaks, by how much (normalised)."""
    problem = _problem(task)
    bound = kinematic_bound(problem)
    assert bound.x is not None and bound.value is not None
    limit_set = LimitSet(problem, Peaks())
    violation = limit_set.violations(limit_set.motion(bound.x[None, :]))[0]
    broken = [f"{k} +{100 * v:.0f}%" for k, v in zip(LIMIT_KINDS, violation, strict=True) if v > 0]
    return f"LP bound {bound.value:.6g}, its optimum breaks " + (", ".join(broken) or "nothing")


NAME = "bench.bench_speed"
"""The module, as stored files name their bench."""


def measure(
    tasks: list[str],
    methods: list[str],
    seeds: int,
    workers: int,
    known: dict[str, float],
) -> dict[str, Any]:
    """Every (task, method, seed) run on a pool of ``workers``: its incumbent trace, its
    evaluations, seconds and stop reason, with each task's size and LP optimum's breaks."""
    wall = time.perf_counter()
    load = os.getloadavg()
    jobs: list[Job] = [
        (task, method, seed) for task in tasks for seed in range(1, seeds + 1) for method in methods
    ]
    results: dict[Job, dict[str, Any]] = {}
    context = multiprocessing.get_context("fork")
    with context.Pool(workers) as pool:
        for done, (job, record) in enumerate(pool.imap_unordered(run_job, jobs), start=1):
            results[job] = record
            print(f"\r  {done}/{len(jobs)} runs", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    return {
        "seeds": seeds,
        "workers": workers,
        "tasks": tasks,
        "methods": methods,
        "known": known,
        "generations": GENERATIONS,
        "load_average": list(load),
        "task_info": {
            task: {
                "dimension": _problem(task).spline.dimension,
                "budget": _problem(task).ga.budget,
                "lp": _lp_breaks(task),
            }
            for task in tasks
        },
        "runs": [
            {"task": task, "method": method, "seed": seed, **results[(task, method, seed)]}
            for (task, method, seed) in jobs
        ],
        "wall_s": time.perf_counter() - wall,
    }


def report(data: dict[str, Any]) -> str:
    """Per task, the table of every method (medians over the seeds, a seed that never reaches
    a target counting as infinite; ratios to CMA-ES's medians of the same run)."""
    seeds, methods = int(data["seeds"]), list(data["methods"])
    runs: dict[Job, dict[str, Any]] = {
        (r["task"], r["method"], int(r["seed"])): r for r in data["runs"]
    }
    known = {task: float(value) for task, value in data["known"].items()}
    load = data["load_average"]
    out: list[str] = []
    line = out.append
    line(
        f"{seeds} seeds per task and method on {data['workers']} worker processes; load average "
        f"{load[0]:.1f} {load[1]:.1f} {load[2]:.1f} before the runs; {data['wall_s']:.0f} s in all."
    )
    for task in data["tasks"]:
        info = data["task_info"][task]
        traces = {
            (m, s): [(float(a), int(b), float(c)) for a, b, c in runs[(task, m, s)]["trace"]]
            for m in methods
            for s in range(1, seeds + 1)
        }
        finals = {key: min((p[2] for p in trace), default=np.inf) for key, trace in traces.items()}
        best = min(finals.values())
        given = known.get(task, np.inf) < best
        best = min(best, known.get(task, np.inf))
        line("")
        line(
            f"**{task}** (D = {info['dimension']}, budget {info['budget']:,} evaluations): best "
            f"known {best:.10g}"
            + (" (given by --best-known)" if given else "")
            + f"; {info['lp']}."
        )
        line("")
        header = "| method | final: median (worst) | feasible |"
        rule = "|---|---|---|"
        for target in TARGETS:
            pct = f"{100 * target:g} %"
            header += f" within {pct} | evals to {pct} | x CMA-ES | s to {pct} | x CMA-ES |"
            rule += "---|---|---|---|---|"
        line(header + " s in all | stop |")
        line(rule + "---|---|")
        reaches = {
            (m, s, t): _reach(traces[(m, s)], best * (1 + t))
            for m in methods
            for s in range(1, seeds + 1)
            for t in TARGETS
        }
        medians: dict[tuple[str, float], tuple[float, float]] = {}
        for method in methods:
            for target in TARGETS:
                hits = [reaches[(method, s, target)] for s in range(1, seeds + 1)]
                evals = [float(r.evaluations) if r else np.inf for r in hits]
                secs = [r.seconds if r else np.inf for r in hits]
                medians[(method, target)] = (_median(evals), _median(secs))
        for method in methods:
            values = [finals[(method, s)] for s in range(1, seeds + 1)]
            feasible = sum(bool(np.isfinite(v)) for v in values)
            final = f"{_fmt(_median(values), 8)} ({_fmt(max(values), 8)})"
            row = f"| `{method}` | {final} | {feasible}/{seeds} |"
            for target in TARGETS:
                reached = sum(reaches[(method, s, target)] is not None for s in range(1, seeds + 1))
                median_evals, median_secs = medians[(method, target)]
                ratios = ["no CMA-ES run", "no CMA-ES run"]  # not "never": not among --methods
                if ("cma", target) in medians:
                    cma_evals, cma_secs = medians[("cma", target)]
                    ratios = [_ratio(median_evals, cma_evals), _ratio(median_secs, cma_secs)]
                row += (
                    f" {reached}/{seeds} | {_fmt(median_evals, 4)} | {ratios[0]} |"
                    f" {_fmt(median_secs)} | {ratios[1]} |"
                )
            record = [runs[(task, method, s)] for s in range(1, seeds + 1)]
            total = _median([float(r["seconds"]) for r in record])
            stops = sorted({str(r["stop"]) for r in record})
            line(row + f" {total:.3g} | {', '.join(stops)[:40]} |")
        proof_line = _proof_line(
            [runs[(task, "solve", s)] for s in range(1, seeds + 1)] if "solve" in methods else [],
            medians.get(("cma", 0.001)),
        )
        if proof_line:
            line("")
            line(proof_line)
    return "\n".join(out)


def _proof_line(record: list[dict[str, Any]], cma: tuple[float, float] | None) -> str:
    """``solve``'s whole wall time (its proof included) and time to proof, medians over the
    seeds, against CMA-ES's median seconds to 0.1 % (which proves nothing); "" for a run
    stored before solve proved (no ``wall``)."""
    if not record or any("wall" not in r for r in record):
        return ""
    walls = [float(r["wall"]) for r in record]
    proofs = [r.get("proof") for r in record]
    proven = sum(bool(p and p["proven"]) for p in proofs)
    to_proof = [float(r["proof_seconds"]) for r in record if r.get("proof_seconds") is not None]
    text = (
        f"`solve` with its proof: whole solve {_fmt(_median(walls))} s wall (median), proven to "
        f"0.1 % in {proven}/{len(record)} seeds"
    )
    if to_proof:
        nodes = [float(p["nodes"]) for p in proofs if p]
        text += f", time to proof {_fmt(_median(to_proof))} s, {_fmt(_median(nodes))} nodes"
    if cma is not None and np.isfinite(cma[1]):
        text += (
            f"; CMA-ES to 0.1 % {_fmt(cma[1])} s: solve's whole wall "
            f"{_fmt(_median(walls) / cma[1], 2)}x CMA-ES's"
        )
    return text + "."


def main(argv: list[str] | None = None) -> int:
    """Run (or ``--load``) and print the report; ``--save`` stores the run."""
    parser = argparse.ArgumentParser(prog="python -m bench.bench_speed", description=__doc__)
    parser.add_argument("--seeds", type=int, default=None, help="seeds per task (default 20)")
    parser.add_argument("--quick", action="store_true", help="3 seeds")
    parser.add_argument("--tasks", nargs="+", choices=list(TASKS), default=list(TASKS))
    parser.add_argument("--methods", nargs="+", choices=METHODS, default=list(METHODS))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--generations",
        type=int,
        default=None,
        help="every task's ga.generations (the budget is population x generations for every "
        "method); default: the task file's",
    )
    parser.add_argument(
        "--best-known",
        nargs="+",
        default=[],
        metavar="TASK=VALUE",
        help=(
            "a feasible objective reached outside this run (e.g. by solve in an earlier one), "
            "used as the best known when lower than this run's: lets `--methods ga cma` be "
            "judged against solve's optimum without running solve"
        ),
    )
    store.add_arguments(parser)
    given = store.arguments(argv)
    args = parser.parse_args(given)
    if args.load is not None:
        print(report(store.load(args.load, NAME)["data"]))
        return 0
    global GENERATIONS
    GENERATIONS = args.generations
    known: dict[str, float] = {}
    for item in args.best_known:
        task, _, value = item.partition("=")
        if task not in TASKS or not value:
            parser.error(
                f"--best-known: expected TASK=VALUE with TASK in {list(TASKS)}, found {item!r}"
            )
        known[task] = float(value)
    metadata = store.run_metadata(NAME, given)
    seeds = args.seeds or (3 if args.quick else 20)
    data = measure(list(args.tasks), list(args.methods), seeds, args.workers, known)
    if args.save is not None:
        store.save(args.save, NAME, metadata, data)
    print(report(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
