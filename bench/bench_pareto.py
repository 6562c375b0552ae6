"""Pareto fronts of jerkplan against pymoo's NSGA-II: ``python -m bench.bench_pareto``.

One task (default: configs/planar2dof-tradeoff.yaml, jerk against base attitude, torque and
base limits binding), one fitness for everybody: `jerkplan.planning.objectives.
ObjectivesFitness` (objectives (P, M) and normalised violations (P, K), counted per
individual; limits and peak objectives at the GA's ``screen`` resolution). Each method's
final feasible front is judged again exactly (peaks between samples located, resolution
``exact``, not counted as evaluations: `solve_front` does this for jerkplan, the bench for
pymoo) before its hypervolume is taken. Ten seeds each of

- ``jerkplan nsga2``: the ``nsga2`` preset (Deb et al. 2002: SBX 0.9/20, polynomial 1/D/20,
  100 individuals, unseeded; duplicate children bred again, as pymoo does), E evaluations;
- ``pymoo NSGA2``: ``pymoo.algorithms.moo.nsga2.NSGA2()`` with every default (100
  individuals, SBX eta 15, PM eta 20, duplicates eliminated), the same box, G = the
  violations (CV = their sum = jerkplan's total), terminated at E evaluations;
- ``jerkplan front``: the default multi-objective preset (DE variation, seeded with the LP
  optimum and single-objective runs, jerk end polished) with about E / 2 evaluations, every
  evaluation counted (seeding and polish included).

Hypervolume of each final feasible front against one reference point for the task: 1.1
times the nadir of the union of every front of the run. Printed: medians per method, the
evaluations actually spent, and the issue's two targets (jerkplan nsga2 median >= pymoo's;
jerkplan front at <= E / 2 evaluations >= pymoo's median at E). ``--diagnose`` adds pymoo
with Deb et al. 2002's choices where its defaults differ (SBX eta 20, every child mutated,
the mating tournament by rank then crowding instead of domination then crowding) and
jerkplan ``nsga2`` keeping duplicate children (``eliminate_duplicates: false``); they do not
move the reference point. Seeds run on a pool of 2
worker processes (one BLAS thread each).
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
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from jerkplan.ga import pareto  # noqa: E402
from jerkplan.ga.moea import feasible_front  # noqa: E402
from jerkplan.planning.front import SEED_SHARE, solve_front  # noqa: E402
from jerkplan.planning.objectives import ObjectivesFitness  # noqa: E402
from jerkplan.planning.solve import SolveOptions  # noqa: E402
from jerkplan.problem.loader import load_problem  # noqa: E402
from jerkplan.problem.model import Problem  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TASKS = {
    "planar": ROOT / "configs" / "planar2dof-tradeoff.yaml",
    "ur5": ROOT / "configs" / "ur5-spacecraft-tradeoff.yaml",
}
POPULATION = 100
POLISH_RESERVE = 300
Floats = NDArray[np.float64]


@dataclass(frozen=True)
class Run:
    method: str
    seed: int
    front: Floats  # (F, M) feasible non-dominated objectives
    evaluations: int
    seconds: float


def _jerkplan(
    task: Path, preset: str, seed: int, evaluations: int, duplicates: bool | None = None
) -> Run:
    problem = load_problem(task)
    generations = max(2, evaluations // POPULATION)
    if preset == "front":
        # seeding spends SEED_SHARE of the front run's budget per non-jerk objective and the
        # short polish of the jerk end about 300 (measured on planar2dof-tradeoff): aim the front
        # run at E / 2 minus those, so that every evaluation counted stays within E / 2
        share = 1.0 + SEED_SHARE * sum(k != problem.objective for k in problem.objectives)
        generations = max(2, int((evaluations / 2 - POLISH_RESERVE) / share) // POPULATION)
    started = time.perf_counter()
    problem = _with_preset(problem, preset, duplicates)
    outcome = solve_front(
        problem, SolveOptions(seed=seed, generations=generations, population=POPULATION)
    )
    seconds = time.perf_counter() - started
    front = outcome.objectives if outcome.feasible else np.zeros((0, len(problem.objectives)))
    name = f"jerkplan {preset}" + ("" if duplicates is None else ", duplicates kept")
    return Run(name, seed, front, outcome.evaluations, seconds)


def _with_preset(problem: Problem, preset: str, duplicates: bool | None = None) -> Problem:
    from dataclasses import replace

    from jerkplan.ga import GASettings

    settings: dict[str, object] = {"preset": preset, "seed": 1}
    if duplicates is not None:
        settings["eliminate_duplicates"] = not duplicates
    return replace(problem, ga=GASettings.model_validate(settings))


def _pymoo(task: Path, seed: int, evaluations: int, as_deb: bool = False) -> Run:
    """pymoo's NSGA2 with its defaults; ``as_deb``: with Deb et al. 2002's choices instead
    where pymoo's defaults differ (SBX eta 20, every child mutated, the mating tournament by
    rank then crowding), duplicates still eliminated."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem as PymooProblem
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM
    from pymoo.optimize import minimize

    problem = load_problem(task)
    fitness = ObjectivesFitness(problem, problem.objectives)
    K = len(fitness.limits.limits)

    class Wrapped(PymooProblem):  # type: ignore[misc]
        def __init__(self) -> None:
            super().__init__(
                n_var=problem.spline.dimension,
                n_obj=len(problem.objectives),
                n_ieq_constr=K,
                xl=problem.search_lower,
                xu=problem.search_upper,
            )

        def _evaluate(self, X: Floats, out: dict[str, Floats], *args: object, **kw: object) -> None:
            ev = fitness(X)
            out["F"] = ev.objectives
            out["G"] = ev.violation  # >= 0 violated, 0 met: pymoo's CV is their sum

    started = time.perf_counter()
    algorithm = NSGA2()
    if as_deb:
        algorithm = NSGA2(crossover=SBX(eta=20, prob=0.9), mutation=PM(eta=20, prob=1.0))
        algorithm.tournament_type = "comp_by_rank_and_crowding"
    result = minimize(Wrapped(), algorithm, ("n_eval", evaluations), seed=seed, verbose=False)
    seconds = time.perf_counter() - started
    pop = result.pop
    F = pop.get("F")
    cv = pop.get("CV").reshape(-1)
    keep = feasible_front(F, np.where(cv <= 0.0, 0.0, cv))
    # judged again exactly, as jerkplan's solve_front judges the front its GA returns
    judged = ObjectivesFitness(problem, problem.objectives, resolution="exact")(pop.get("X")[keep])
    front = judged.objectives[feasible_front(judged.objectives, judged.violation.sum(axis=1))]
    name = "pymoo as Deb" if as_deb else "pymoo NSGA2"
    return Run(name, seed, front, fitness.evaluations, seconds)


def _job(args: tuple[str, str, int, int]) -> Run:
    method, task, seed, evaluations = args
    if method == "pymoo":
        return _pymoo(Path(task), seed, evaluations)
    if method == "pymoo-deb":
        return _pymoo(Path(task), seed, evaluations, as_deb=True)
    if method == "nsga2-duplicates":
        return _jerkplan(Path(task), "nsga2", seed, evaluations, duplicates=True)
    return _jerkplan(Path(task), method, seed, evaluations)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", choices=sorted(TASKS), default="planar")
    parser.add_argument("--evaluations", type=int, default=10_000, help="E, per run")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--diagnose",
        action="store_true",
        help="also run pymoo with Deb's choices and jerkplan nsga2 keeping duplicates",
    )
    args = parser.parse_args(argv)
    task = TASKS[args.task]
    E = args.evaluations
    jobs = [
        (method, str(task), seed, E)
        for seed in range(1, args.seeds + 1)
        for method in ("nsga2", "pymoo", "front")
        + (("pymoo-deb", "nsga2-duplicates") if args.diagnose else ())
    ]
    started = time.perf_counter()
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        runs = pool.map(_job, jobs)
    wall = time.perf_counter() - started
    main = ("jerkplan nsga2", "pymoo NSGA2", "jerkplan front")  # only these set the reference
    fronts = [r.front for r in runs if r.front.shape[0] and r.method in main]
    union = np.vstack(fronts)
    reference = 1.1 * union.max(axis=0)
    methods = ("jerkplan nsga2", "pymoo NSGA2", "jerkplan front") + (
        ("pymoo as Deb", "jerkplan nsga2, duplicates kept") if args.diagnose else ()
    )
    load = os.getloadavg()[0]
    print(f"bench_pareto: {task.relative_to(ROOT)}, E = {E} evaluations, {args.seeds} seeds")
    print(f"reference point (1.1 x nadir of all fronts): {np.array2string(reference, precision=4)}")
    print(f"wall {wall:.0f} s on {args.workers} workers; load average {load:.1f} at the end")
    print()
    print(
        f"{'method':31s} {'median HV':>12s} {'min HV':>10s} {'max HV':>10s} "
        f"{'median evals':>13s} {'median s':>9s} {'median size':>12s}"
    )
    medians: dict[str, float] = {}
    for method in methods:
        mine = [r for r in runs if r.method == method]
        hv = [pareto.hypervolume(r.front, reference) if r.front.size else 0.0 for r in mine]
        medians[method] = statistics.median(hv)
        print(
            f"{method:31s} {medians[method]:12.5g} {min(hv):10.5g} {max(hv):10.5g} "
            f"{statistics.median(r.evaluations for r in mine):13.0f} "
            f"{statistics.median(r.seconds for r in mine):9.1f} "
            f"{statistics.median(r.front.shape[0] for r in mine):12.0f}"
        )
    print()
    ratio = medians["jerkplan nsga2"] / medians["pymoo NSGA2"]
    front_evals = statistics.median(r.evaluations for r in runs if r.method == "jerkplan front")
    print(
        f"target 1: jerkplan nsga2 median HV >= pymoo's: ratio {ratio:.4f} "
        f"({'met' if ratio >= 1.0 else 'NOT met'})"
    )
    ratio2 = medians["jerkplan front"] / medians["pymoo NSGA2"]
    half = front_evals <= E / 2
    print(
        f"target 2: jerkplan front with {front_evals:.0f} evaluations (<= {E // 2}: "
        f"{'yes' if half else 'no'}) reaches pymoo's median HV at {E}: ratio {ratio2:.4f} "
        f"({'met' if ratio2 >= 1.0 and half else 'NOT met'})"
    )
    if args.diagnose:
        print(
            "diagnosis: jerkplan nsga2 / pymoo as Deb: "
            f"{medians['jerkplan nsga2'] / medians['pymoo as Deb']:.4f}; pymoo as Deb / pymoo "
            f"NSGA2: {medians['pymoo as Deb'] / medians['pymoo NSGA2']:.4f}; jerkplan nsga2 / "
            f"its run keeping duplicates: "
            f"{medians['jerkplan nsga2'] / medians['jerkplan nsga2, duplicates kept']:.4f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
