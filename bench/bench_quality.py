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
``--quick``: fewer seeds. ``--save FILE.json`` stores every run's record (`bench.store`);
``--load FILE.json`` prints the report of a stored run.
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

from bench import store  # noqa: E402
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
from jerkplan.limits import FEASIBILITY_TOLERANCE, LimitSet, Peaks  # noqa: E402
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
    checker = LimitSet(problem, Peaks())
    return np.asarray(checker.violations(checker.motion(x[None, :]))[0])


def _objective(problem: Problem, x: FloatArray) -> float:
    """The problem's objective of ``x`` (D,)."""
    return float(objective_values(problem.spline, x[None, :], problem.objective)[0])


def _within_limits(problem: Problem, X: FloatArray) -> NDArray[np.bool_]:
    """Each row of X (P, D) meets every limit with no allowance at all (margins >= 0)."""
    checker = LimitSet(problem, Peaks())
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


NAME = "bench.bench_quality"
"""The module, as stored files name their bench."""


def measure(
    kin_seeds: int, paper_seeds: int, full_seeds: int, cli_runs: int, workers: int
) -> dict[str, Any]:
    """Every run on a pool of ``workers`` (its record), each task's certified optimum and the
    CLI's wall times: everything `report` prints."""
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
    with context.Pool(workers) as pool:
        for done, (job, record) in enumerate(pool.imap_unordered(run_job, jobs), start=1):
            results[job] = record
            print(f"\r  {done}/{len(jobs)} runs", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    pool_seconds = time.perf_counter() - wall
    cli_times, cli_info = _time_cli(cli_runs)
    tasks: dict[str, dict[str, Any]] = {}
    for task in KINEMATIC_TASKS:
        problem = _problem(task.name)
        bound = kinematic_bound(problem)
        info: dict[str, Any] = {
            "dimension": problem.spline.dimension,
            "status": bound.status,
            "message": bound.message,
            "note": task.note,
            "optimum": bound.value,
        }
        if bound.status == "optimal" and bound.value is not None and bound.x is not None:
            own = own_kinematic_lp(problem)
            info["own"] = own.value
            info["v_use"], info["a_use"] = limit_use(problem, bound.x)
        tasks[task.name] = info
    full_bound = kinematic_bound(full)
    return {
        "seeds": {"kinematic": kin_seeds, "paper": paper_seeds, "full": full_seeds},
        "workers": workers,
        "runs": [
            {"kind": k, "name": n, "seed": s, "budget": b, "record": results[(k, n, s, b)]}
            for (k, n, s, b) in jobs
        ],
        "tasks": tasks,
        "full": {
            "path": str(FULL_TASK.relative_to(ROOT)),
            "bound": full_bound.value,
            "status": full_bound.status,
            "budget": budget,
            "preset": full_settings.preset,
            "population": full_settings.population,
            "generations": full_settings.generations,
        },
        "cli": {"runs": cli_runs, "seconds": cli_times, "info": cli_info},
        "pool_s": pool_seconds,
        "wall_s": time.perf_counter() - wall,
    }


def _value(value: float | None) -> float:
    """A stored objective: None (stored for infinity, infeasible) as infinity."""
    return float("inf") if value is None else float(value)


def report(data: dict[str, Any]) -> str:
    """The report of `measure`'s numbers, as markdown."""
    kin_seeds = int(data["seeds"]["kinematic"])
    paper_seeds = int(data["seeds"]["paper"])
    full_seeds = int(data["seeds"]["full"])
    results = {(r["kind"], r["name"], int(r["seed"])): r["record"] for r in data["runs"]}
    out: list[str] = []
    line = out.append
    line(
        f"Seeds: kinematic tasks 1..{kin_seeds} (`default` preset and the `cma` engine), "
        f'`paper` preset 1..{paper_seeds}, full task 1..{full_seeds}; "within 1 %" counts '
        f"feasible seeds only; {data['workers']} worker processes, {data['wall_s']:.0f} s in all."
    )
    line("")
    line(
        "| kinematic-only task | D | certified optimum | own LP | `default` GA alone within 1 % "
        "(median, worst gap) | after polish | LP certified | `cma` engine within 1 % (median "
        "gap) | `paper` preset median gap (feasible) |"
    )
    line("|---|---|---|---|---|---|---|---|---|")
    shortfalls: list[str] = []
    strict_missed = 0
    for name in [t.name for t in KINEMATIC_TASKS if t.name in data["tasks"]]:
        info = data["tasks"][name]
        if info["status"] != "optimal" or info["optimum"] is None:
            line(f"| {name} | LP {info['status']}: {info['message']} |")
            continue
        optimum = float(info["optimum"])
        own = "n/a" if info.get("own") is None else f"{_gap(float(info['own']), optimum):+.0e}"
        records = [results[("solve", name, s)] for s in range(1, kin_seeds + 1)]
        ga_gaps = [_gap(_value(r["ga"]), optimum) for r in records]
        pol_gaps = [_gap(_value(r["polish"]), optimum) for r in records]
        certified = sum(bool(r["certified"]) for r in records)
        cma_gaps = [
            _gap(_value(results[("engine-cma", name, s)]["ga"]), optimum)
            for s in range(1, kin_seeds + 1)
        ]
        paper_gaps = [
            _gap(_value(results[("paper", name, s)]["ga"]), optimum)
            for s in range(1, paper_seeds + 1)
        ]
        strict_missed += sum(
            bool(np.isfinite(_value(r["ga"]))) and not r["ga_strict"] for r in records
        )
        ga_ok = sum(g <= WITHIN for g in ga_gaps)
        pol_ok = sum(g <= WITHIN for g in pol_gaps)
        cma_ok = sum(g <= WITHIN for g in cma_gaps)
        feasible_paper = sum(bool(np.isfinite(g)) for g in paper_gaps)
        note = str(info["note"]).replace("|", "\\|")  # a cell's | would end it
        line(
            f"| {name} ({note}) | {info['dimension']} | {optimum:.6g} | {own} | "
            f"**{ga_ok}/{kin_seeds}** ({_pct(_median(ga_gaps)).strip()}, "
            f"{_pct(max(ga_gaps)).strip()}) | {pol_ok}/{kin_seeds} | {certified}/{kin_seeds} | "
            f"**{cma_ok}/{kin_seeds}** ({_pct(_median(cma_gaps)).strip()}) | "
            f"{_pct(_median(paper_gaps)).strip()} ({feasible_paper}/{paper_seeds}) |"
        )
        if kin_seeds - ga_ok > kin_seeds / 20:
            shortfalls.append(
                f"{name}: GA alone within 1 % on {ga_ok}/{kin_seeds} seeds (target >= 19/20); "
                f"after polish {pol_ok}/{kin_seeds}; the engine with the cma preset "
                f"{cma_ok}/{kin_seeds}"
            )
    line("")
    line(
        "own LP: relative difference of the bench's independent LP; after polish: the polish "
        "step's own result; LP certified: runs where solve_problem then certified the LP "
        "optimum (feasible) and returned it; `cma` engine: the GA engine alone with the cma "
        "preset (lambda = 2 D, the task's budget; bench_speed's ga-cma), from the baseline, "
        f"no polish. Feasible = every normalised violation <= {BENCH_TOLERANCE:g}; "
        f"{strict_missed} feasible GA results exceed {FEASIBILITY_TOLERANCE:g} by round-off."
    )
    line("")
    full = data["full"]
    full_records = [results[("solve", "full", s)] for s in range(1, full_seeds + 1)]
    cma_records = [results[("cma", "full", s)] for s in range(1, full_seeds + 1)]
    bound = full["bound"]
    line(
        f"Full task `{full['path']}` (torque and base limits binding), seeds 1..{full_seeds}, "
        f"{full['budget']:,} evaluations each ({full['preset']} preset, population "
        f"{full['population']}, {full['generations']} generations); kinematic LP lower bound "
        f"{_value(bound):.6g} ({full['status']}):"
    )
    line("")
    line("| | median objective | feasible | gap to the bound | / CMA-ES's median - 1 |")
    line("|---|---|---|---|---|")
    cma_med = _median([_value(c["best"]) for c in cma_records])
    rows = (
        ("`default` GA alone (no polish)", [_value(r["ga"]) for r in full_records]),
        ("GA + polish", [_value(r["polish"]) for r in full_records]),
        ("`solve` (GA + polish, certificate)", [_value(r["final"]) for r in full_records]),
        ("CMA-ES (pycma, restarts, penalty)", [_value(c["best"]) for c in cma_records]),
    )
    for label, values in rows:
        median = _median(values)
        feasible = sum(bool(np.isfinite(v)) for v in values)
        gap = _pct(_gap(median, float(bound))).strip() if bound is not None else "-"
        line(
            f"| {label} | {median:.8g} | {feasible}/{full_seeds} | {gap} | "
            f"{(median - cma_med) / cma_med:+.2e} |"
        )
        if label.startswith(("`default`", "`solve`")) and not (
            feasible == full_seeds and median <= cma_med
        ):
            shortfalls.append(f"full task: {label} is not at least as good as CMA-ES")
    line("")
    cma_exact = _median([_value(c["best_exact"]) for c in cma_records])
    final_med = _median([_value(r["final"]) for r in full_records])
    solve_exact = sum(bool(r["final_exact"]) for r in full_records)
    restarts = np.mean([c["restarts"] for c in cma_records])
    line(
        f"With no allowance (every margin >= 0): `solve` within limits on {solve_exact}/"
        f"{full_seeds} seeds; CMA-ES median {cma_exact:.10g}, `solve` median {final_med:.10g} "
        f"({(final_med - cma_exact) / cma_exact:+.2e}). CMA-ES: pycma, popsize "
        f"{cma_records[0]['popsize']}, sigma0 0.3 of the box, from the baseline knots, penalty "
        f"weight {PENALTY_WEIGHT:g}, restarts from uniform starts while budget remains (mean "
        f"{restarts:.1f}). Median seconds per run in the pool: `solve` "
        f"{_median([float(r['seconds']) for r in full_records]):.1f}, CMA-ES "
        f"{_median([float(c['seconds']) for c in cma_records]):.1f}."
    )
    cli = data["cli"]
    info = ", ".join(
        f"{k} = {v['value'] if isinstance(v, dict) and 'value' in v else v}"
        for k, v in sorted(cli["info"].items())
        if k != "json"
    )
    line("")
    line(
        f"`jerkplan solve {full['path']} --quiet -o /tmp/x.csv`: "
        f"{statistics.median(cli['seconds']):.2f} s wall, median of {cli['runs']} ({info})."
    )
    if shortfalls:
        line("")
        line("Shortfalls: " + "; ".join(shortfalls) + ".")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """Run (or ``--load``) and print the report; ``--save`` stores the run."""
    parser = argparse.ArgumentParser(prog="python -m bench.bench_quality", description=__doc__)
    parser.add_argument("--seeds", type=int, default=None, help="kinematic seeds (default 20)")
    parser.add_argument("--quick", action="store_true", help="few seeds, one CLI run")
    parser.add_argument("--workers", type=int, default=2)
    store.add_arguments(parser)
    given = store.arguments(argv)
    args = parser.parse_args(given)
    if args.load is not None:
        print(report(store.load(args.load, NAME)["data"]))
        return 0
    metadata = store.run_metadata(NAME, given)
    kin_seeds = args.seeds or (3 if args.quick else 20)
    paper_seeds = min(kin_seeds, 2 if args.quick else 10)
    full_seeds = min(kin_seeds, 1 if args.quick else 10)
    data = measure(kin_seeds, paper_seeds, full_seeds, 1 if args.quick else 3, args.workers)
    if args.save is not None:
        store.save(args.save, NAME, metadata, data)
    print(report(data))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
