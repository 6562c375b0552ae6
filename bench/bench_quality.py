"""Solution quality of jerkplan, every number in one run: ``python -m bench.bench_quality``.

1. Kinematic-only tasks (q, v, a limits; no torque or base limits; `bench.quality_tasks`):
   the certified optimum is the kinematic LP (`kinematic_bound`, cross-checked by the
   independent LP of `bench.quality_lp`). For the ``default`` preset: seeds whose GA best
   (no polish) is feasible and within 1 % of the optimum, median and worst gap; the same
   after polish (`solve_problem(..., polish=True)`; the polish's own result, before the
   certification step that substitutes the LP optimum when it is feasible); and the
   ``paper`` preset's median gap; and the GA engine alone with the ``cma`` preset
   (bench_speed's ``ga-cma``: lambda = 2 D, the task's budget, from the baseline, no polish).
   Seeds 1..N.
2. The full configs/planar2dof.yaml (torque and base limits binding): ``default`` GA (no
   polish / with polish) against CMA-ES (pycma) with the same evaluation budget and the same
   `ProblemFitness`, penalised as objective + 1e3 * total normalised violation, in the unit
   box mapped onto the search box, default popsize, restarts while budget remains; each
   generation's candidates are one fitness call. Median best-feasible objective over seeds.
3. Wall time (median of 3) and evaluations of ``jerkplan solve configs/planar2dof.yaml``.

Seeds run on a pool of worker processes (``--workers``, default 2; one BLAS thread each).
``--quick``: fewer seeds.
"""

from __future__ import annotations

import os

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import multiprocessing  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from functools import cache  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from bench.bench_speed import cma_engine_settings  # noqa: E402
from bench.quality_lp import own_kinematic_lp  # noqa: E402
from bench.quality_tasks import (  # noqa: E402
    FULL_TASK,
    KINEMATIC_TASKS,
    ROOT,
    limit_use,
    load_kinematic,
)
from jerkplan.bound.lp import kinematic_bound  # noqa: E402
from jerkplan.ga import GASettings, run_ga  # noqa: E402
from jerkplan.limits import FEASIBILITY_TOLERANCE, LimitSet  # noqa: E402
from jerkplan.planning.fitness import ProblemFitness  # noqa: E402
from jerkplan.planning.solve import SolveOptions, solve_problem  # noqa: E402
from jerkplan.problem.loader import load_problem  # noqa: E402
from jerkplan.problem.model import FloatArray, Problem  # noqa: E402
from jerkplan.trajectory.baseline import baseline_knots  # noqa: E402
from jerkplan.trajectory.objectives import objective_values  # noqa: E402

PENALTY_WEIGHT = 1e3
"""CMA-ES fitness: objective + PENALTY_WEIGHT * sum of the normalised violations."""

WITHIN = 0.01
"""The issue's quality bar: within 1 % of the certified optimum."""

BENCH_TOLERANCE = 1e-6
"""Largest normalised violation the bench counts as feasible. FEASIBILITY_TOLERANCE (1e-9) is
also checked and reported: on binding limits the GA's best sits on the boundary and can exceed
1e-9 by round-off (e.g. 1.0000004e-9) while the engine itself calls it feasible."""

Job = tuple[str, str, int]
Record = dict[str, Any]


# ------------------------------------------------------------------ workers


@cache
def _problem(name: str) -> Problem:
    if name == "full":
        return load_problem(FULL_TASK)
    task = next(t for t in KINEMATIC_TASKS if t.name == name)
    return load_kinematic(task.path)


def _assess(problem: Problem, x: FloatArray) -> tuple[float, bool]:
    """Exact objective and feasibility (every limit within BENCH_TOLERANCE) of ``x``.

    Judged by the exact rule (`LimitSet` at its default resolution: the one the report and
    `status` use), not by the GA's screening bound, which is conservative by design and would
    count a point exactly on a binding limit as over it.
    """
    return float(_objective(problem, x)), bool(
        (_exact_violation(problem, x) <= BENCH_TOLERANCE).all()
    )


def _strict(problem: Problem, x: FloatArray) -> bool:
    """Feasible within FEASIBILITY_TOLERANCE (the report's, 1e-9), by the exact rule."""
    return bool((_exact_violation(problem, x) <= FEASIBILITY_TOLERANCE).all())


def _exact_violation(problem: Problem, x: FloatArray) -> FloatArray:
    """Normalised violation (L,) of ``x`` (D,) at every instant (`LimitSet`'s exact rule)."""
    checker = LimitSet(problem)
    return np.asarray(checker.violations(checker.motion(x[None, :]))[0])


def _objective(problem: Problem, x: FloatArray) -> float:
    """The problem's objective of ``x`` (D,)."""
    return float(objective_values(problem.spline, x[None, :], problem.objective)[0])


def _within_limits(problem: Problem, X: FloatArray) -> NDArray[np.bool_]:
    """Each row of X (P, D) meets every limit with no allowance at all (margins >= 0)."""
    checker = LimitSet(problem)
    return np.asarray((checker.margins(checker.motion(X)) >= 0.0).all(axis=1))


def _solve_job(name: str, seed: int) -> Record:
    problem = _problem(name)
    start = time.perf_counter()
    outcome = solve_problem(problem, SolveOptions(seed=seed, polish=True, force_search=True))
    seconds = time.perf_counter() - start
    assert outcome.ga is not None
    ga_objective, ga_feasible = _assess(problem, outcome.ga.best_x)
    polished_x = outcome.ga.best_x
    if outcome.polished is not None and (
        outcome.polished.objective_after < outcome.polished.objective_before
    ):
        polished_x = outcome.polished.x
    polish_objective, polish_feasible = _assess(problem, polished_x)
    final_objective, final_feasible = _assess(problem, outcome.x)
    return {
        "ga": ga_objective if ga_feasible else float("inf"),
        "polish": polish_objective if polish_feasible else float("inf"),
        "final": final_objective if final_feasible else float("inf"),
        "final_exact": bool(_within_limits(problem, outcome.x[None, :])[0]),
        "ga_strict": _strict(problem, outcome.ga.best_x),
        "certified": outcome.certified,
        "source": outcome.source,
        "ga_evaluations": outcome.ga.evaluations,
        "evaluations": outcome.evaluations,
        "seconds": seconds,
    }


def _paper_job(name: str, seed: int) -> Record:
    problem = _problem(name)
    fitness = ProblemFitness(problem)
    settings = GASettings.model_validate({"preset": "paper"})
    result = run_ga(
        fitness,
        problem.search_lower,
        problem.search_upper,
        settings,
        seed=seed,
        initial=baseline_knots(problem.spline)[None, :],
    )
    objective, feasible = _assess(problem, result.best_x)
    return {"ga": objective if feasible else float("inf"), "evaluations": result.evaluations}


def _engine_cma_job(name: str, seed: int) -> Record:
    """The GA engine alone with the ``cma`` preset (bench_speed's ``ga-cma``: lambda = 2 D,
    the task's budget), from the baseline, no LP seed, no polish."""
    problem = _problem(name)
    settings = GASettings.model_validate(cma_engine_settings(problem))
    result = run_ga(
        ProblemFitness(problem),
        problem.search_lower,
        problem.search_upper,
        settings,
        seed=seed,
        initial=np.clip(baseline_knots(problem.spline), problem.search_lower, problem.search_upper)[
            None, :
        ],
    )
    objective, feasible = _assess(problem, result.best_x)
    return {"ga": objective if feasible else float("inf"), "evaluations": result.evaluations}


def _cma_job(name: str, seed: int, budget: int) -> Record:
    import cma

    problem = _problem(name)
    fitness = ProblemFitness(problem)
    lower, upper = problem.search_lower, problem.search_upper
    width = upper - lower
    dimension = lower.shape[0]
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    z0: FloatArray = (baseline_knots(problem.spline) - lower) / width
    best = float("inf")
    best_exact = float("inf")  # no allowance: every margin >= 0
    restarts = 0
    while fitness.evaluations < budget:
        es = cma.CMAEvolutionStrategy(
            np.clip(z0, 0.0, 1.0),
            0.3,
            {
                "bounds": [0.0, 1.0],
                "seed": seed * 1000 + restarts,
                "maxfevals": budget - fitness.evaluations,
                "verbose": -9,
            },
        )
        while not es.stop():
            remaining = budget - fitness.evaluations
            if remaining <= 0:
                break
            Z = np.asarray(es.ask(), dtype=np.float64)
            X = lower + Z * width
            evaluation = fitness(X[: max(remaining, 0)] if remaining < len(X) else X)
            if len(evaluation.objective) < len(X):  # last, partial generation: score only
                Z = Z[: len(evaluation.objective)]
            total = evaluation.violation.sum(axis=1)
            # judged by the rule jerkplan's own results must meet: a penalty method hovers just
            # outside a binding limit, and 1e-6 over the torque limit is worth ~1e-9 in jerk
            feasible = (evaluation.violation <= FEASIBILITY_TOLERANCE).all(axis=1)
            if feasible.any():
                best = min(best, float(evaluation.objective[feasible].min()))
                better = np.flatnonzero(feasible & (evaluation.objective < best_exact))
                if better.size:
                    exact = better[_within_limits(problem, X[better])]
                    if exact.size:
                        best_exact = min(best_exact, float(evaluation.objective[exact].min()))
            if len(Z) < es.popsize:
                break
            es.tell(list(Z), list(evaluation.objective + PENALTY_WEIGHT * total))
        restarts += 1
        z0 = np.asarray(rng.uniform(0.0, 1.0, dimension), dtype=np.float64)
    return {
        "best": best,
        "best_exact": best_exact,
        "evaluations": fitness.evaluations,
        "restarts": restarts - 1,
        "popsize": 4 + int(3 * np.log(dimension)),
        "seconds": time.perf_counter() - start,
    }


def run_job(job: tuple[str, str, int, int]) -> tuple[tuple[str, str, int, int], Record]:
    kind, name, seed, budget = job
    if kind == "solve":
        return job, _solve_job(name, seed)
    if kind == "paper":
        return job, _paper_job(name, seed)
    if kind == "engine-cma":
        return job, _engine_cma_job(name, seed)
    return job, _cma_job(name, seed, budget)


# ------------------------------------------------------------------ report


def _gap(value: float, optimum: float) -> float:
    return (value - optimum) / optimum


def _pct(value: float) -> str:
    if not np.isfinite(value):
        return "infeas."
    return f"{100.0 * value:7.3f}%"


def _median(values: list[float]) -> float:
    return float(statistics.median(values)) if values else float("nan")


def _time_cli(runs: int) -> tuple[list[float], dict[str, Any]]:
    times: list[float] = []
    info: dict[str, Any] = {}
    for _ in range(runs):
        command = [
            str(ROOT / ".venv" / "bin" / "jerkplan"),
            "solve",
            str(FULL_TASK),
            "--quiet",
            "-o",
            "/tmp/x.csv",
        ]
        start = time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True, check=False, cwd=ROOT)
        times.append(time.perf_counter() - start)
        if done.returncode != 0:
            info["error"] = f"exit {done.returncode}: {done.stderr.strip()[-300:]}"
            continue
        json_path = Path("/tmp/x.json")
        for word in done.stdout.split():
            if word.endswith(".json"):
                json_path = Path(word)
        document = json.loads(json_path.read_text(encoding="utf-8"))
        info = {
            "json": str(json_path),
            "ga.evaluations": (document.get("ga") or {}).get("evaluations"),
            "evaluations": document.get("evaluations"),
            "objective": document.get("objective"),
            "source": document.get("source"),
            "status": document.get("status"),
        }
    return times, info


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.bench_quality", description=__doc__)
    parser.add_argument("--seeds", type=int, default=None, help="kinematic seeds (default 20)")
    parser.add_argument("--quick", action="store_true", help="few seeds, one CLI run")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    kin_seeds = args.seeds or (3 if args.quick else 20)
    paper_seeds = min(kin_seeds, 2 if args.quick else 10)
    full_seeds = min(kin_seeds, 1 if args.quick else 10)
    cli_runs = 1 if args.quick else 3
    wall = time.perf_counter()

    full = _problem("full")
    full_settings = GASettings.model_validate(full.ga.resolved())
    budget = full_settings.population + (full_settings.generations - 1) * full_settings.offspring

    jobs: list[tuple[str, str, int, int]] = []
    for seed in range(1, full_seeds + 1):
        jobs += [("solve", "full", seed, 0), ("cma", "full", seed, budget)]
    for task in sorted(KINEMATIC_TASKS, key=lambda t: not t.name.startswith("ur5")):
        jobs += [("solve", task.name, seed, 0) for seed in range(1, kin_seeds + 1)]
        jobs += [("paper", task.name, seed, 0) for seed in range(1, paper_seeds + 1)]
        jobs += [("engine-cma", task.name, seed, 0) for seed in range(1, kin_seeds + 1)]
    results: dict[tuple[str, str, int, int], Record] = {}
    context = multiprocessing.get_context("fork")
    with context.Pool(args.workers) as pool:
        for done, (job, record) in enumerate(pool.imap_unordered(run_job, jobs), start=1):
            results[job] = record
            print(f"\r  {done}/{len(jobs)} runs", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    pool_seconds = time.perf_counter() - wall
    cli_times, cli_info = _time_cli(cli_runs)

    out: list[str] = []
    line = out.append
    line("jerkplan solution quality (bench/bench_quality.py)")
    line(
        f"seeds: kinematic 1..{kin_seeds} (default preset), paper preset 1..{paper_seeds}, "
        f"full task 1..{full_seeds}; 'within 1%' counts feasible seeds only"
    )
    line("")
    line("1. Kinematic-only tasks (no torque/base limits): optimum = kinematic LP (certified)")
    header = (
        f"{'task':<16}{'D':>3} {'LP optimum':>11} {'own LP':>9} {'v/a use':>11} | "
        f"{'GA <=1%':>7} {'med gap':>8} {'worst':>8} | {'pol <=1%':>8} {'med gap':>8} "
        f"{'worst':>8} | {'cert':>5} | {'cma <=1%':>8} {'med gap':>8} | {'paper med':>9}"
    )
    line(header)
    line("-" * len(header))
    shortfalls: list[str] = []
    strict_missed = 0
    for task in KINEMATIC_TASKS:
        problem = _problem(task.name)
        bound = kinematic_bound(problem)
        own = own_kinematic_lp(problem)
        if bound.status != "optimal" or bound.value is None or bound.x is None:
            line(f"{task.name:<16} LP {bound.status}: {bound.message}")
            continue
        optimum = bound.value
        own_text = "n/a" if own.value is None else f"{_gap(own.value, optimum):+.0e}"
        v_use, a_use = limit_use(problem, bound.x)
        use = f"{v_use:4.2f}/{a_use:4.2f}".replace("nan", " -- ")
        records = [results[("solve", task.name, s, 0)] for s in range(1, kin_seeds + 1)]
        ga_gaps = [_gap(r["ga"], optimum) for r in records]
        pol_gaps = [_gap(r["polish"], optimum) for r in records]
        certified = sum(bool(r["certified"]) for r in records)
        engine_cma = [results[("engine-cma", task.name, s, 0)] for s in range(1, kin_seeds + 1)]
        cma_gaps = [_gap(r["ga"], optimum) for r in engine_cma]
        cma_ok = sum(g <= WITHIN for g in cma_gaps)
        paper = [results[("paper", task.name, s, 0)] for s in range(1, paper_seeds + 1)]
        paper_gaps = [_gap(r["ga"], optimum) for r in paper]
        strict_missed += sum(np.isfinite(r["ga"]) and not r["ga_strict"] for r in records)
        ga_ok = sum(g <= WITHIN for g in ga_gaps)
        pol_ok = sum(g <= WITHIN for g in pol_gaps)
        line(
            f"{task.name:<16}{problem.spline.dimension:>3} {optimum:11.6g} {own_text:>9} "
            f"{use:>11} | {ga_ok:>3}/{kin_seeds:<3} {_pct(_median(ga_gaps)):>8} "
            f"{_pct(max(ga_gaps)):>8} | {pol_ok:>4}/{kin_seeds:<3} {_pct(_median(pol_gaps)):>8} "
            f"{_pct(max(pol_gaps)):>8} | {certified:>2}/{kin_seeds:<2} | "
            f"{cma_ok:>4}/{kin_seeds:<3} {_pct(_median(cma_gaps)):>8} | "
            f"{_pct(_median(paper_gaps)):>9} "
            f"({sum(np.isfinite(g) for g in paper_gaps)}/{paper_seeds} feas.)"
        )
        if kin_seeds - ga_ok > kin_seeds / 20:
            shortfalls.append(
                f"{task.name}: GA alone within 1% on {ga_ok}/{kin_seeds} seeds "
                f"(target >= 19/20); after polish {pol_ok}/{kin_seeds}; the engine with the "
                f"cma preset {cma_ok}/{kin_seeds}"
            )
    line(
        "  own LP: relative difference of the bench's independent LP; v/a use: max |v|/limit "
        "and max |a|/limit at the LP optimum (1.00 = binding);"
    )
    line(
        "  pol: the polish step's own result; cert: runs where solve_problem then certified "
        "the LP optimum (feasible) and returned it."
    )
    line(
        "  cma: the GA engine alone with the cma preset (CMA-ES inside the engine, lambda = 2 D, "
        "the task's budget; bench_speed's ga-cma), from the baseline, no polish."
    )
    line(
        f"  feasible = every normalised violation <= {BENCH_TOLERANCE:g}; {strict_missed} "
        f"feasible GA results exceed FEASIBILITY_TOLERANCE {FEASIBILITY_TOLERANCE:g} by round-off"
    )
    line("  tasks: " + "; ".join(f"{t.name} = {t.note}" for t in KINEMATIC_TASKS))
    line("")

    line(f"2. Full task {FULL_TASK.relative_to(ROOT)} (torque and base limits binding)")
    full_bound = kinematic_bound(full)
    full_records = [results[("solve", "full", s, 0)] for s in range(1, full_seeds + 1)]
    cma_records = [results[("cma", "full", s, budget)] for s in range(1, full_seeds + 1)]
    line(
        f"  kinematic LP lower bound {full_bound.value:.6g} ({full_bound.status}); "
        f"budget {budget} evaluations ({full_settings.preset} preset, population "
        f"{full_settings.population}, {full_settings.generations} generations)"
    )
    line(
        f"  {'seed':>4} {'GA':>10} {'GA+polish':>10} {'solve x':>10} {'CMA-ES':>10} "
        f"{'CMA evals':>9}"
    )
    for s, r, c in zip(range(1, full_seeds + 1), full_records, cma_records, strict=True):
        line(
            f"  {s:>4} {r['ga']:10.8g} {r['polish']:10.8g} {r['final']:10.8g} "
            f"{c['best']:10.8g} {c['evaluations']:>9}"
        )
    ga_med = _median([r["ga"] for r in full_records])
    pol_med = _median([r["polish"] for r in full_records])
    cma_med = _median([c["best"] for c in cma_records])
    feasible_ga = sum(np.isfinite(r["ga"]) for r in full_records)
    feasible_cma = sum(np.isfinite(c["best"]) for c in cma_records)
    line(
        f"  median best-feasible: GA {ga_med:.6g} ({feasible_ga}/{full_seeds} feasible), "
        f"GA+polish {pol_med:.6g}, CMA-ES {cma_med:.6g} ({feasible_cma}/{full_seeds} feasible)"
    )
    if full_bound.value is not None:
        line(
            f"  median gap to the LP lower bound: GA {_pct(_gap(ga_med, full_bound.value))}, "
            f"GA+polish {_pct(_gap(pol_med, full_bound.value))}, "
            f"CMA-ES {_pct(_gap(cma_med, full_bound.value))}"
        )
    line(f"  GA vs CMA-ES median, relative: {(ga_med - cma_med) / cma_med:+.2e}")
    verdict = "yes" if feasible_ga == full_seeds and ga_med <= cma_med else "NO"
    line(f"  default GA (no polish) feasible on every seed and median <= CMA-ES: {verdict}")
    if verdict == "NO":
        shortfalls.append("full task: default GA alone is not at least as good as CMA-ES")
    final_med = _median([r["final"] for r in full_records])
    feasible_final = sum(np.isfinite(r["final"]) for r in full_records)
    line(
        f"  solve (GA + polish) vs CMA-ES median, relative: {(final_med - cma_med) / cma_med:+.2e}"
    )
    verdict = "yes" if feasible_final == full_seeds and final_med <= cma_med else "NO"
    line(
        f"  jerkplan solve (default, polish on) feasible on every seed, median <= CMA-ES: {verdict}"
    )
    if verdict == "NO":
        shortfalls.append("full task: jerkplan solve is not at least as good as CMA-ES")
    cma_exact = _median([c["best_exact"] for c in cma_records])
    solve_exact = sum(r["final_exact"] for r in full_records)
    line(
        f"  with no allowance (every margin >= 0): solve within limits on {solve_exact}/"
        f"{full_seeds} seeds; CMA-ES median best {cma_exact:.10g}, solve median {final_med:.10g}"
        f" ({(final_med - cma_exact) / cma_exact:+.2e})"
    )
    line(
        f"  CMA-ES: pycma, popsize {cma_records[0]['popsize']}, sigma0 0.3 of the box, "
        f"x0 = baseline knots, penalty weight {PENALTY_WEIGHT:g}, restarts from uniform x0 "
        f"while budget remains (mean {np.mean([c['restarts'] for c in cma_records]):.1f})"
    )
    solve_seconds = np.median([r["seconds"] for r in full_records])
    cma_seconds = np.median([c["seconds"] for c in cma_records])
    line(
        f"  median seconds per run (inside the {args.workers}-worker pool): "
        f"solve {solve_seconds:.1f}, CMA-ES {cma_seconds:.1f}"
    )
    line("")
    line(f"3. jerkplan solve {FULL_TASK.relative_to(ROOT)} --quiet -o /tmp/x.csv ({cli_runs} runs)")
    line(
        f"  wall time median {statistics.median(cli_times):.2f} s "
        f"(runs: {', '.join(f'{t:.2f}' for t in cli_times)})"
    )
    line(
        "  from the JSON: "
        + ", ".join(f"{key} = {value}" for key, value in cli_info.items() if key != "json")
    )
    line("")
    line(
        f"total wall time {time.perf_counter() - wall:.0f} s (pool {pool_seconds:.0f} s, "
        f"{args.workers} workers)"
    )
    if shortfalls:
        line("shortfalls:")
        out.extend(f"  - {text}" for text in shortfalls)
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
