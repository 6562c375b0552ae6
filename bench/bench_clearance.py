"""The clearance limit: clear at every instant, and what it costs.

Run: ``python -m bench.bench_clearance [--seeds N] [--tasks FILE ...] [--save FILE.json]``
(``--load FILE.json`` prints a stored run's report).

For each task (default ``bench/tasks/ur5-light.yaml`` and ``panda-light.yaml``) and seed,
``solve_problem`` three times in one process, side by side: without a clearance limit; with
a non-binding one (1 cm from the spacecraft, 5 mm between links: below what the motion comes
to); and with a binding one (90 % of the start's and goal's own distance to the spacecraft,
which the unconstrained motion dips below, 5 mm between links). Each clearance solution is
then checked independently of the limit's code: a 1 ms scan of the stand-in distances
(`ClearanceGeometry.distances` at `spline.evaluate` times: the closest scanned instant less
the requirement, which must be >= -1e-6 m for a result judged met), and coal on the meshes at
each category's closest instant (result.json's pairs).

Times are CPU seconds (``time.process_time``; the machine is shared). Per evaluation (one
trajectory of a GA population of 100 random ones, median of 5): the screen's clearance
search (`ClearanceJudge.minima` as the `Screen` rule runs it) against the dynamics on the
same samples (`free_floating_dynamics`, what every evaluation of these tasks pays).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

from bench import store
from jerkplan.limits.clearance import SCREEN_TOLERANCE, ClearanceJudge
from jerkplan.limits.clearance_report import clearance_pairs
from jerkplan.planning.report import build_report
from jerkplan.planning.solve import SolveOptions, solve_problem
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem
from jerkplan.problem.overrides import parse_override
from jerkplan.robot.batch import DynamicsWorkspace, free_floating_dynamics

NAME = "bench.bench_clearance"
"""The module, as stored files name their bench."""
TASKS = ("bench/tasks/ur5-light.yaml", "bench/tasks/panda-light.yaml")
SCAN = 0.001
"""s: the independent scan's spacing."""
MET = -1e-6
"""m: a scan margin at least this is clear (the issue's check)."""
VARIANTS = ("non-binding", "binding")


def _scan_margin(problem: Problem, x: np.ndarray) -> float:
    """Smallest (distance - required) over a 1 ms scan of every checked pair, m."""
    geometry, required = problem.clearance, problem.limits.clearance
    assert geometry is not None and required is not None
    spline = problem.spline
    times = np.concatenate([np.arange(0.0, spline.knot_times[-1], SCAN), spline.knot_times])
    need = np.asarray(required)[geometry.category]
    worst = np.inf
    for chunk in np.array_split(times, max(1, times.size // 2000)):
        d, _, _ = geometry.distances(spline.evaluate(x, chunk, 0))
        worst = min(worst, float((d - need).min()))
    return worst


def _population(problem: Problem) -> np.ndarray:
    rng = np.random.default_rng(0)
    low, high = problem.search_lower, problem.search_upper
    return np.asarray(low + (high - low) * rng.random((100, low.size)))


def _per_evaluation(problem: Problem, repeats: int = 5) -> dict[str, float]:
    """CPU seconds per trajectory: the screen's clearance search and the dynamics."""
    assert problem.clearance is not None and problem.limits.clearance is not None
    X = _population(problem)
    samples = problem.spline.samples(X)
    n = samples.shape[-1]
    states = [samples[:, k].reshape(-1, n) for k in range(3)]
    workspace = DynamicsWorkspace()
    screen, dynamics = [], []
    for _ in range(repeats):
        judge = ClearanceJudge(problem, problem.clearance, problem.limits.clearance)
        start = time.process_time()
        judge.minima(X, samples, SCREEN_TOLERANCE, False)
        screen.append(time.process_time() - start)
        start = time.process_time()
        free_floating_dynamics(problem.robot, *states, workspace=workspace)
        dynamics.append(time.process_time() - start)
    size = X.shape[0]
    return {
        "screen_s": statistics.median(screen) / size,
        "dynamics_s": statistics.median(dynamics) / size,
    }


def _solve(problem: Problem, seed: int) -> tuple[float, np.ndarray, bool]:
    start = time.process_time()
    outcome = solve_problem(problem, SolveOptions(seed=seed))
    seconds = time.process_time() - start
    return seconds, np.asarray(outcome.x), build_report(problem, outcome.x).feasible


def _variants(path: Path) -> dict[str, list[str]]:
    probe = load_problem(path, [parse_override("limits.clearance=0.0")])
    assert probe.clearance is not None
    ends = np.stack([probe.spline.start.q, probe.spline.goal.q])
    d, _, _ = probe.clearance.distances(ends)
    spacecraft = float(d[:, probe.clearance.category == 0].min())
    return {
        "non-binding": ["limits.clearance.spacecraft=0.01", "limits.clearance.self=0.005"],
        "binding": [
            f"limits.clearance.spacecraft={0.9 * spacecraft:.4f}",
            "limits.clearance.self=0.005",
        ],
    }


def measure(args: argparse.Namespace) -> dict[str, Any]:
    """Per task: the overrides of each variant, the per-evaluation costs, and per seed the
    three solves' CPU seconds, feasibility and the independent checks."""
    tasks: dict[str, Any] = {}
    for task in args.tasks:
        path = Path(task)
        plain = load_problem(path)
        variants = _variants(path)
        problems = {
            name: load_problem(path, [parse_override(s) for s in sets])
            for name, sets in variants.items()
        }
        runs = []
        for seed in range(1, args.seeds + 1):
            seconds, _, ok = _solve(plain, seed)
            run: dict[str, Any] = {"seed": seed, "none": {"cpu_s": seconds, "feasible": ok}}
            for name, problem in problems.items():
                seconds, x, ok = _solve(problem, seed)
                meshes = [
                    {"category": p.category, "mesh": p.mesh_distance, "required": p.required}
                    for p in clearance_pairs(problem, x)
                ]
                run[name] = {
                    "cpu_s": seconds,
                    "feasible": ok,
                    "scan_margin": _scan_margin(problem, x),
                    "meshes": meshes,
                }
            runs.append(run)
            print(f"{task} seed {seed} done", flush=True)
        tasks[task] = {
            "overrides": variants,
            "per_evaluation": _per_evaluation(problems["non-binding"]),
            "runs": runs,
        }
    return {"seeds": args.seeds, "scan_s": SCAN, "tasks": tasks}


def _mesh_clear(meshes: list[dict[str, Any]]) -> bool:
    return all(m["mesh"] is None or m["mesh"] >= m["required"] for m in meshes)


def report(data: dict[str, Any]) -> str:
    """Markdown: per task, the per-evaluation costs, then per variant the time ratio to the
    solve without clearance, feasibility and the independent checks over the seeds."""
    lines = [
        f"{data['seeds']} seed(s) per task; CPU seconds; independent scan every "
        f"{1e3 * data['scan_s']:g} ms.",
        "",
        "| task | clearance | solve time / without (median, max) | feasible | "
        "clear on the 1 ms scan (smallest margin) | meshes clear at the closest instants |",
        "|---|---|---|---|---|---|",
    ]
    costs = []
    for task, found in data["tasks"].items():
        runs = found["runs"]
        name = Path(task).name
        base = [r["none"]["cpu_s"] for r in runs]
        for variant in VARIANTS:
            ratio = [r[variant]["cpu_s"] / b for r, b in zip(runs, base, strict=True)]
            feasible = sum(bool(r[variant]["feasible"]) for r in runs)
            margins = [r[variant]["scan_margin"] for r in runs]
            clear = sum(m >= MET for m, r in zip(margins, runs, strict=True))
            meshes = sum(_mesh_clear(r[variant]["meshes"]) for r in runs)
            overrides = ", ".join(f"`{s}`" for s in found["overrides"][variant])
            lines.append(
                f"| {name} | {variant}: {overrides} | {statistics.median(ratio):.2f}x, "
                f"{max(ratio):.2f}x | {feasible}/{len(runs)} | {clear}/{len(runs)} "
                f"({1e3 * min(margins):.3g} mm) | {meshes}/{len(runs)} |"
            )
        cost = found["per_evaluation"]
        costs.append(
            f"| {name} | {1e3 * cost['screen_s']:.3f} ms | {1e3 * cost['dynamics_s']:.3f} ms "
            f"| {cost['screen_s'] / cost['dynamics_s']:.2f} |"
        )
    lines += [
        "",
        "Per evaluation (one trajectory of a population of 100, median of 5):",
        "",
        "| task | screen's clearance search | dynamics | ratio |",
        "|---|---|---|---|",
        *costs,
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog=f"python -m {NAME}", description=__doc__)
    parser.add_argument("--seeds", type=int, default=10, help="seeds per task (default 10)")
    parser.add_argument("--tasks", nargs="*", default=list(TASKS))
    return store.run(parser, NAME, measure, report, argv)


if __name__ == "__main__":
    raise SystemExit(main())
