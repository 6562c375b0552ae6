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
jerkplan ``nsga2`` keeping duplicate children (``eliminate_duplicates: false``) and
``jerkplan NSGA-II with pymoo's parameters`` (the ``nsga2`` preset with pymoo's SBX eta 15 and
a mutation rate of 0.9 / D per gene, the per-gene rate of pymoo's ``PM(prob=0.9)``: the
implementations compared at the same settings); they do not move the reference point.
``--extra`` adds any of these rows, or pymoo's defaults with one of Deb's choices at a time
(``pymoo-eta20``, ``pymoo-pm1``, ``pymoo-rank``), to learn which default carries a
difference, or jerkplan's ``nsga2`` mating otherwise (``nsga2-shuffled``: the preset's
selection before it read the pool's crowding, ``selection: shuffled-tournament``, the
crowding recomputed on the survivors and winner k mated with winner P/2 + k;
``nsga2-reference``: Deb's reference code's tournament, constrained domination before
crowding, ``selection: dominance-tournament``; ``nsga2-pymoo-mating``: that at pymoo's
parameters; bench/operators.py registers both selections). With extras (or
``--intervals``) each method's median ratio to pymoo's is printed with a 90 % bootstrap
interval over the seeds (each method's seeds resampled separately, 2,000 resamples, fixed
generator).

Every run's front is deterministic per seed, so runs can be kept and re-reported:
``--save FILE.npz`` stores them (after every run, with the run's `bench.store.run_metadata`:
commit, lock, machine, command; `load_metadata` reads it, `markdown` renders the file for
docs/benchmarks.md; ``--resume`` keeps the runs already in the file, reported or not, and
runs only the missing ones); ``--load FILE.npz`` (repeatable,
later files replacing earlier runs of the same method and seed) reports from stored runs
instead of running, taking seeds 1 .. ``--seeds`` only (``--first-seed`` F: F .. F + seeds
- 1, for a run too), so a 30-seed run also gives the exact 10-seed report (the reference
point is recomputed from the fronts of the seeds reported), and a run of seeds 31-100
loaded with one of 1-30 gives the 100-seed report. ``--methods`` limits what runs (for
example only ``nsga2`` after a change to it, loaded with an earlier run's pymoo and front
runs of the same fitness). ``--baseline METHOD`` takes every median ratio against METHOD
instead of pymoo, with intervals, and reports runs without all three main methods (for
example two jerkplan rows on seeds that have no pymoo runs); a target is printed only when
its methods have runs of equally many seeds. Seeds run on a pool of ``--workers`` (default 2) worker
processes (one BLAS thread each).
"""

from __future__ import annotations

import os

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import multiprocessing  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, replace  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from bench import operators, store  # noqa: E402
from jerkplan.ga import pareto  # noqa: E402
from jerkplan.ga.goals import feasible_front  # noqa: E402
from jerkplan.limits import Peaks  # noqa: E402
from jerkplan.planning.front import SEED_SHARE, solve_front  # noqa: E402
from jerkplan.planning.objectives import ObjectivesFitness  # noqa: E402
from jerkplan.planning.solve import SolveOptions  # noqa: E402
from jerkplan.problem.loader import load_problem  # noqa: E402
from jerkplan.problem.model import Problem  # noqa: E402

operators.register()  # shade, shuffled-tournament, dominance-tournament

ROOT = Path(__file__).resolve().parents[1]
TASKS = {
    "planar": ROOT / "configs" / "planar2dof-tradeoff.yaml",
    "ur5": ROOT / "configs" / "ur5-spacecraft-tradeoff.yaml",
}
POPULATION = 100
POLISH_RESERVE = 300
Floats = NDArray[np.float64]

MAIN = {"nsga2": "jerkplan nsga2", "pymoo": "pymoo NSGA2", "front": "jerkplan front"}
"""The methods of the issue's targets: only their fronts set the reference point."""
EXTRA = {
    "pymoo-deb": "pymoo as Deb",
    "nsga2-duplicates": "jerkplan nsga2, duplicates kept",
    "nsga2-pymoo": "jerkplan NSGA-II with pymoo's parameters",
    "pymoo-eta20": "pymoo, SBX eta 20 only",
    "pymoo-pm1": "pymoo, every child mutated only",
    "pymoo-rank": "pymoo, rank tournament only",
    "nsga2-shuffled": "jerkplan nsga2, survivors' crowding (before)",
    "nsga2-reference": "jerkplan nsga2, Deb's code's mating",
    "nsga2-pymoo-mating": "jerkplan NSGA-II, pymoo's parameters and mating",
}
"""Diagnostic rows (``--extra``): labels by key."""
MATING = {
    "nsga2-shuffled": "shuffled-tournament",
    "nsga2-reference": "dominance-tournament",
    "nsga2-pymoo-mating": "dominance-tournament",
}
"""The selection of the jerkplan rows that mate otherwise than ``nsga2``'s
``crowded-tournament`` (docs/operators.md, "NSGA-II")."""
DIAGNOSE = ("pymoo-deb", "nsga2-duplicates", "nsga2-pymoo")
PYMOO_DEFAULTS: dict[str, float | str] = {
    "eta": 15.0,
    "mutated": 0.9,
    "tournament": "comp_by_dom_and_crowding",
}
PYMOO_VARIANTS: dict[str, dict[str, float | str]] = {
    "pymoo": {},
    "pymoo-deb": {"eta": 20.0, "mutated": 1.0, "tournament": "comp_by_rank_and_crowding"},
    "pymoo-eta20": {"eta": 20.0},
    "pymoo-pm1": {"mutated": 1.0},
    "pymoo-rank": {"tournament": "comp_by_rank_and_crowding"},
}
"""pymoo's NSGA2 settings that differ from its defaults, per method key."""


@dataclass(frozen=True)
class Run:
    method: str
    seed: int
    front: Floats  # (F, M) feasible non-dominated objectives
    evaluations: int
    seconds: float


def _jerkplan(task: Path, method: str, seed: int, evaluations: int) -> Run:
    problem = load_problem(task)
    preset = "front" if method == "front" else "nsga2"
    generations = max(2, evaluations // POPULATION)
    if preset == "front":
        # seeding spends SEED_SHARE of the front run's budget per non-jerk objective and the
        # short polish of the jerk end about 300 (measured on planar2dof-tradeoff): aim the front
        # run at E / 2 minus those, so that every evaluation counted stays within E / 2
        share = 1.0 + SEED_SHARE * sum(k != problem.objective for k in problem.objectives)
        generations = max(2, int((evaluations / 2 - POLISH_RESERVE) / share) // POPULATION)
    started = time.perf_counter()
    problem = _with_preset(problem, preset, _overrides(method, problem.spline.dimension))
    outcome = solve_front(
        problem, SolveOptions(seed=seed, generations=generations, population=POPULATION)
    )
    seconds = time.perf_counter() - started
    assert outcome.front is not None
    front = (
        outcome.front.objectives
        if outcome.front.feasible
        else np.zeros((0, len(problem.objectives)))
    )
    return Run(method, seed, front, outcome.evaluations, seconds)


def _overrides(method: str, dimension: int) -> dict[str, object]:
    """GA settings of a jerkplan method beyond its preset's."""
    mating: dict[str, object] = {"selection": MATING[method]} if method in MATING else {}
    if method == "nsga2-duplicates":
        return {"eliminate_duplicates": False}
    if method in ("nsga2-pymoo", "nsga2-pymoo-mating"):
        # pymoo's SBX(eta=15) and PM(prob=0.9): each child mutated with probability 0.9, each
        # of its genes then with 1/D, is a per-gene rate of 0.9 / D (jerkplan draws the genes
        # independently, pymoo the child first: the same rate, slightly different joint law)
        return {
            "crossover": {"name": "sbx", "probability": 0.9, "eta": 15.0, "per_variable": 0.5},
            "mutation": {"name": "polynomial", "probability": 0.9 / dimension, "eta": 20.0},
            **mating,
        }
    return mating


def _with_preset(problem: Problem, preset: str, overrides: dict[str, object]) -> Problem:
    from jerkplan.ga import GASettings

    settings: dict[str, object] = {"preset": preset, "seed": 1, **overrides}
    return replace(problem, ga=GASettings.model_validate(settings))


def _pymoo(task: Path, method: str, seed: int, evaluations: int) -> Run:
    """pymoo's NSGA2 with its defaults, or with those of `PYMOO_VARIANTS` [method] changed
    (SBX eta; the share of children mutated; the mating tournament's type), duplicates
    always eliminated."""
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
    changed = PYMOO_VARIANTS[method]
    algorithm = NSGA2()
    if changed:
        choice = {**PYMOO_DEFAULTS, **changed}
        algorithm = NSGA2(
            crossover=SBX(eta=choice["eta"], prob=0.9), mutation=PM(eta=20, prob=choice["mutated"])
        )
        algorithm.tournament_type = choice["tournament"]
    result = minimize(Wrapped(), algorithm, ("n_eval", evaluations), seed=seed, verbose=False)
    seconds = time.perf_counter() - started
    pop = result.pop
    F = pop.get("F")
    cv = pop.get("CV").reshape(-1)
    keep = feasible_front(F, np.where(cv <= 0.0, 0.0, cv))
    front = np.zeros((0, len(problem.objectives)))
    if keep.size:
        # judged again exactly, as jerkplan's solve_front judges the front its GA returns
        exact = ObjectivesFitness(problem, problem.objectives, Peaks())
        judged = exact(pop.get("X")[keep])
        front = judged.objectives[feasible_front(judged.objectives, judged.violation.sum(axis=1))]
    return Run(method, seed, front, fitness.evaluations, seconds)


def _job(args: tuple[str, str, int, int]) -> Run:
    method, task, seed, evaluations = args
    if method in PYMOO_VARIANTS:
        return _pymoo(Path(task), method, seed, evaluations)
    return _jerkplan(Path(task), method, seed, evaluations)


def _label(method: str) -> str:
    return MAIN.get(method) or EXTRA[method]


def _save(
    path: Path,
    runs: list[Run],
    task: str,
    evaluations: int,
    metadata: dict[str, object] | None = None,
) -> None:
    """Every run's front and counts in one .npz (keys run<i>_front; a table of the rest),
    with the run's `bench.store.run_metadata` as JSON text (key ``metadata``) when given."""
    arrays: dict[str, NDArray[np.generic]] = {f"run{i}_front": r.front for i, r in enumerate(runs)}
    if metadata is not None:
        arrays["metadata"] = np.array(json.dumps(metadata, sort_keys=True))
    arrays["methods"] = np.array([r.method for r in runs])
    arrays["seeds"] = np.array([r.seed for r in runs])
    arrays["evaluations"] = np.array([r.evaluations for r in runs])
    arrays["seconds"] = np.array([r.seconds for r in runs])
    arrays["task"] = np.array(task)
    arrays["budget"] = np.array(evaluations)
    tmp = path.with_name(path.name + ".part.npz")
    np.savez(tmp, **arrays)  # type: ignore[arg-type]
    os.replace(tmp, path)


def _load(paths: list[Path], task: str, evaluations: int) -> dict[tuple[str, int], Run]:
    """Runs by (method, seed) from .npz files written by ``--save``, later files winning."""
    runs: dict[tuple[str, int], Run] = {}
    known = {*MAIN, *EXTRA}
    for path in paths:
        unknown: set[str] = set()
        with np.load(path) as data:
            if str(data["task"]) != task or int(data["budget"]) != evaluations:
                raise SystemExit(
                    f"{path}: runs of {data['task']} at E = {int(data['budget'])}, "
                    f"expected {task} at E = {evaluations}"
                )
            for i, method in enumerate(data["methods"]):
                run = Run(
                    str(method),
                    int(data["seeds"][i]),
                    np.asarray(data[f"run{i}_front"], dtype=np.float64),
                    int(data["evaluations"][i]),
                    float(data["seconds"][i]),
                )
                if run.method not in known:  # a row since removed or renamed
                    unknown.add(run.method)
                    continue
                runs[(run.method, run.seed)] = run
        if unknown:
            print(f"{path}: runs of methods this bench no longer has left out: {sorted(unknown)}")
    return runs


def load_metadata(path: Path) -> dict[str, Any] | None:
    """The `bench.store.run_metadata` stored in a ``--save`` file, or None (older files)."""
    with np.load(path) as data:
        if "metadata" not in data:
            return None
        metadata: dict[str, Any] = json.loads(str(data["metadata"]))
        return metadata


def _reference(runs: list[Run]) -> Floats:
    """1.1 x the nadir of the fronts of the main methods among ``runs`` (of every method
    when none of the main ones is there)."""
    present = {r.method for r in runs}
    setters = set(MAIN) & present or present  # the methods whose fronts set the reference
    union = np.vstack([r.front for r in runs if r.front.shape[0] and r.method in setters])
    return np.asarray(1.1 * union.max(axis=0), dtype=np.float64)


def _volumes(runs: list[Run], reference: Floats) -> dict[str, list[float]]:
    """Each method's hypervolumes against ``reference``, in seed order (0 for no front)."""
    volumes: dict[str, list[float]] = {}
    for run in sorted(runs, key=lambda r: r.seed):
        hv = pareto.hypervolume(run.front, reference) if run.front.size else 0.0
        volumes.setdefault(run.method, []).append(hv)
    return volumes


def _targets(runs: list[Run], medians: dict[str, float], evaluations: int) -> list[str]:
    """The issue's two targets, each when its methods have runs of equally many seeds."""
    counts = {m: sum(r.method == m for r in runs) for m in medians}
    pymoo = counts.get("pymoo")
    out = []
    if {"nsga2", "pymoo"} <= set(medians) and counts["nsga2"] == pymoo:
        ratio = _ratio(medians["nsga2"], medians["pymoo"])
        out.append(
            f"target 1: jerkplan nsga2 median HV >= pymoo's: ratio {ratio:.4f} "
            f"({'met' if ratio >= 1.0 else 'NOT met'})"
        )
    if {"front", "pymoo"} <= set(medians) and counts["front"] == pymoo:
        front_evals = statistics.median(r.evaluations for r in runs if r.method == "front")
        ratio2 = _ratio(medians["front"], medians["pymoo"])
        half = front_evals <= evaluations / 2
        out.append(
            f"target 2: jerkplan front with {front_evals:.0f} evaluations (<= "
            f"{evaluations // 2}: {'yes' if half else 'no'}) reaches pymoo's median HV at "
            f"{evaluations}: ratio {ratio2:.4f} "
            f"({'met' if ratio2 >= 1.0 and half else 'NOT met'})"
        )
    return out


def markdown(path: Path, seeds: int | None = None) -> str:
    """The report of a ``--save`` file of the main methods as a markdown table (for
    docs/benchmarks.md): medians over seeds 1 .. ``seeds`` (all when None), the ratio of each
    median hypervolume to pymoo's with a 90 % bootstrap interval over the seeds."""
    with np.load(path) as data:
        task, budget = str(data["task"]), int(data["budget"])
    stored = _load([path], task, budget)
    runs = [r for key, r in sorted(stored.items()) if seeds is None or key[1] <= seeds]
    reference = _reference(runs)
    volumes = _volumes(runs, reference)
    methods = [m for m in [*MAIN, *EXTRA] if m in volumes]
    count = max(len(v) for v in volumes.values())
    lines = [
        f"configs/{task}, E = {budget:,} evaluations per run, {count} seeds; hypervolume "
        f"against 1.1 x the nadir of the three main methods' fronts, "
        f"({', '.join(f'{value:.5g}' for value in reference)}); ratios to pymoo's median "
        "with a 90 % bootstrap interval over the seeds.",
        "",
        "| method | evaluations (median) | median hypervolume | / pymoo's [90 %] | min .. max "
        "| front points (median) | s per run (median) |",
        "|---|---|---|---|---|---|---|",
    ]
    rng = np.random.default_rng(0)
    for method in methods:
        mine = [r for r in runs if r.method == method]
        hv = volumes[method]
        if method == "pymoo":
            ratio = "1"
        else:
            low, high = _median_ratio_interval(hv, volumes["pymoo"], rng)
            value = _ratio(statistics.median(hv), statistics.median(volumes["pymoo"]))
            ratio = f"**{value:.3f}** [{low:.3f}, {high:.3f}]"
        lines.append(
            f"| {_label(method)} | {statistics.median(r.evaluations for r in mine):,.0f} | "
            f"{statistics.median(hv):.4f} | {ratio} | {min(hv):.4f} .. {max(hv):.4f} | "
            f"{statistics.median(r.front.shape[0] for r in mine):.0f} | "
            f"{statistics.median(r.seconds for r in mine):.1f} |"
        )
    medians = {method: statistics.median(hv) for method, hv in volumes.items()}
    lines += ["", *(f"- {text}" for text in _targets(runs, medians, budget))]
    return "\n".join(lines)


def _ratio(a: float, b: float) -> float:
    """a / b; inf (or nan for 0 / 0) when b is 0, as for a method that found nothing feasible."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(np.float64(a) / np.float64(b))


def _median_ratio_interval(
    mine: list[float], theirs: list[float], rng: np.random.Generator, resamples: int = 2000
) -> tuple[float, float]:
    """5th and 95th percentiles of median(mine*) / median(theirs*) over bootstrap resamples
    of each list separately (the methods' seeds are not paired)."""
    a, b = np.asarray(mine), np.asarray(theirs)
    ra = np.median(a[rng.integers(0, a.size, size=(resamples, a.size))], axis=1)
    rb = np.median(b[rng.integers(0, b.size, size=(resamples, b.size))], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        low, high = np.percentile(ra / rb, [5.0, 95.0])
    return float(low), float(high)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", choices=sorted(TASKS), default="planar")
    parser.add_argument("--evaluations", type=int, default=10_000, help="E, per run")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument(
        "--first-seed", type=int, default=1, help="seeds first .. first + seeds - 1 (default 1)"
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--diagnose",
        action="store_true",
        help="also run pymoo with Deb's choices, jerkplan nsga2 keeping duplicates and jerkplan "
        "NSGA-II with pymoo's parameters",
    )
    parser.add_argument(
        "--extra", action="append", choices=sorted(EXTRA), default=[], help="add a diagnostic row"
    )
    parser.add_argument(
        "--methods",
        default=",".join(MAIN),
        help="comma-separated main methods to run (default: all three)",
    )
    parser.add_argument("--intervals", action="store_true", help="print bootstrap intervals")
    parser.add_argument(
        "--baseline",
        choices=sorted([*MAIN, *EXTRA]),
        default="pymoo",
        help="the method the median ratios are taken against (default pymoo); another "
        "baseline reports runs without all three main methods, with intervals",
    )
    parser.add_argument("--save", type=Path, help="store every run's front (.npz)")
    parser.add_argument(
        "--resume", action="store_true", help="keep the runs already in --save's file"
    )
    parser.add_argument(
        "--load", type=Path, action="append", default=[], help="report from stored runs"
    )
    given = store.arguments(argv)
    args = parser.parse_args(given)
    metadata = {} if args.load else store.run_metadata("bench.bench_pareto", given)
    if args.resume and not args.save:
        parser.error("--resume needs --save")
    task = TASKS[args.task]
    E = args.evaluations
    extras = list(dict.fromkeys([*(DIAGNOSE if args.diagnose else ()), *args.extra]))
    chosen = [m for m in args.methods.split(",") if m]
    unknown = [m for m in chosen if m not in MAIN]
    if unknown:
        parser.error(f"--methods: unknown {', '.join(unknown)}; expected some of {', '.join(MAIN)}")
    wanted = [*chosen, *extras]
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    started = time.perf_counter()
    stored = _load(args.load, task.name, E)
    if args.load:
        runs = [stored[key] for key in sorted(stored) if key[1] in seeds]
        wall = 0.0
    else:
        done = _load([args.save], task.name, E) if args.resume and args.save.exists() else {}
        runs = [done[(m, s)] for s in seeds for m in wanted if (m, s) in done]
        others = [r for key, r in done.items() if key[0] not in wanted or key[1] not in seeds]
        jobs = [(m, str(task), s, E) for s in seeds for m in wanted if (m, s) not in done]
        with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
            for run in pool.imap(_job, jobs):
                runs.append(run)
                if args.save:  # after every run, so that --resume loses nothing
                    wall = time.perf_counter() - started
                    info = {**metadata, "wall_s": round(wall, 1), "workers": args.workers}
                    _save(args.save, runs + others, task.name, E, info)
        wall = time.perf_counter() - started
        runs.sort(key=lambda r: (r.method, r.seed))  # the order of a report from --load
        if args.save:
            kept = f", and {len(others)} other runs kept" if others else ""
            print(f"saved {len(runs)} runs to {args.save} ({len(jobs)} run now){kept}")
    present = {r.method for r in runs}
    base = args.baseline
    if base == "pymoo" and not set(MAIN) <= present:
        print(
            f"no report: the runs hold {', '.join(sorted(present))}, not all of {', '.join(MAIN)}"
        )
        return 0
    if base not in present or len(present) < 2:
        print(f"no report: the runs hold {', '.join(sorted(present))}, not {base} and another")
        return 0
    methods = [m for m in [*MAIN, *EXTRA] if m in present]
    counts = {m: sum(r.method == m for r in runs) for m in methods}
    reference = _reference(runs)
    load = os.getloadavg()[0]
    print(f"bench_pareto: {task.relative_to(ROOT)}, E = {E} evaluations, {args.seeds} seeds")
    if args.load or args.first_seed != 1:
        origin = f"loaded from {', '.join(str(p) for p in args.load)}" if args.load else "run"
        print(f"runs {origin}, seeds {seeds.start}..{seeds.stop - 1}")
        if len(set(counts.values())) > 1:
            print(f"runs per method: {counts}")
    print(f"reference point (1.1 x nadir of all fronts): {np.array2string(reference, precision=4)}")
    if not args.load:
        print(f"wall {wall:.0f} s on {args.workers} workers; load average {load:.1f} at the end")
    print()
    width = max(31, *(len(_label(m)) for m in methods))
    print(
        f"{'method':{width}s} {'median HV':>12s} {'min HV':>10s} {'max HV':>10s} "
        f"{'median evals':>13s} {'median s':>9s} {'median size':>12s}"
    )
    medians: dict[str, float] = {}
    volumes = _volumes(runs, reference)
    for method in methods:
        mine = [r for r in runs if r.method == method]
        hv = volumes[method]
        medians[method] = statistics.median(hv)
        print(
            f"{_label(method):{width}s} {medians[method]:12.5g} {min(hv):10.5g} {max(hv):10.5g} "
            f"{statistics.median(r.evaluations for r in mine):13.0f} "
            f"{statistics.median(r.seconds for r in mine):9.1f} "
            f"{statistics.median(r.front.shape[0] for r in mine):12.0f}"
        )
    print()
    for text in _targets(runs, medians, E):
        print(text)
    if {"pymoo-deb", "nsga2-duplicates", "nsga2", "pymoo"} <= present:
        print(
            "diagnosis: jerkplan nsga2 / pymoo as Deb: "
            f"{_ratio(medians['nsga2'], medians['pymoo-deb']):.4f}; pymoo as Deb / pymoo "
            f"NSGA2: {_ratio(medians['pymoo-deb'], medians['pymoo']):.4f}; jerkplan nsga2 / "
            f"its run keeping duplicates: "
            f"{_ratio(medians['nsga2'], medians['nsga2-duplicates']):.4f}"
        )
    if len(methods) > len(MAIN) or args.intervals or base != "pymoo":
        print()
        print(
            f"median HV / {_label(base)}'s median, with a 90 % bootstrap interval over the seeds:"
        )
        rng = np.random.default_rng(0)
        for method in methods:
            if method == base:
                continue
            low, high = _median_ratio_interval(volumes[method], volumes[base], rng)
            print(
                f"  {_label(method):{width}s} {_ratio(medians[method], medians[base]):.4f} "
                f"[{low:.4f}, {high:.4f}]"
            )
        if base == "pymoo" and "nsga2-pymoo" in methods:
            low, high = _median_ratio_interval(volumes["nsga2"], volumes["nsga2-pymoo"], rng)
            print(
                f"  jerkplan nsga2 / jerkplan NSGA-II with pymoo's parameters: "
                f"{_ratio(medians['nsga2'], medians['nsga2-pymoo']):.4f} [{low:.4f}, {high:.4f}]"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
