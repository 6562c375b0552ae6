"""The clearance limit: clear at every instant, and what it costs.

Run: ``python -m bench.bench_clearance [--seeds N] [--tasks FILE ...]``.

For each task (default ``bench/tasks/ur5-light.yaml`` and ``panda-light.yaml``) and seed,
``solve_problem`` three times in one process: without a clearance limit; with a non-binding
one (1 cm from the spacecraft, 5 mm between links: below what the motion comes to); and with
a binding one (90 % of the start's and goal's own distance to the spacecraft, which the
unconstrained motion dips below, 5 mm between links). Each clearance solution is then
checked independently of the limit's code: a 1 ms scan of the stand-in distances
(`ClearanceGeometry.distances` at `spline.evaluate` times: the closest scanned instant less
the requirement, which must be >= -1e-6 m for a result judged met), and coal on the meshes at
each category's closest instant (result.json's pairs).

Times are CPU seconds (``time.process_time``; the machine is shared). The screen's cost per
evaluation: one GA population of 100 judged by the `Screen` rule with and without the
clearance limit (the dynamics' cost is the one without), median of 5.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from jerkplan.limits import LimitSet, Screen
from jerkplan.limits.clearance_report import clearance_pairs
from jerkplan.planning.report import build_report
from jerkplan.planning.solve import SolveOptions, solve_problem
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem
from jerkplan.problem.overrides import parse_override

TASKS = ("bench/tasks/ur5-light.yaml", "bench/tasks/panda-light.yaml")
SCAN = 0.001
"""s: the independent scan's spacing."""


def _scan_margin(problem: Problem, x: np.ndarray) -> float:
    """Smallest (distance - required) over a 1 ms scan of every checked pair, m."""
    geometry, required = problem.clearance, problem.limits.clearance
    assert geometry is not None and required is not None
    spline = problem.spline
    times = np.concatenate([np.arange(0.0, spline.knot_times[-1], SCAN), spline.knot_times])
    worst = np.inf
    for chunk in np.array_split(times, max(1, times.size // 2000)):
        d, _, _ = geometry.distances(spline.evaluate(x, chunk, 0))
        worst = min(worst, float((d - np.asarray(required)[geometry.category]).min()))
    return worst


def _screen_cost(problem: Problem, repeats: int = 5) -> float:
    """CPU seconds per trajectory of a Screen judgement of 100 random trajectories."""
    rng = np.random.default_rng(0)
    X = problem.search_lower + (problem.search_upper - problem.search_lower) * rng.random(
        (100, problem.search_lower.size)
    )
    limit_set = LimitSet(problem, Screen())
    times = []
    for _ in range(repeats):
        start = time.process_time()
        limit_set.motion(X)
        times.append(time.process_time() - start)
    return statistics.median(times) / 100


def _solve(problem: Problem, seed: int) -> tuple[float, np.ndarray, bool]:
    start = time.process_time()
    outcome = solve_problem(problem, SolveOptions(seed=seed))
    seconds = time.process_time() - start
    return seconds, np.asarray(outcome.x), build_report(problem, outcome.x).feasible


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--tasks", nargs="*", default=list(TASKS))
    args = parser.parse_args()
    for task in args.tasks:
        path = Path(task)
        plain = load_problem(path)
        probe = load_problem(path, [parse_override("limits.clearance=0.0")])
        assert probe.clearance is not None
        ends = np.stack([probe.spline.start.q, probe.spline.goal.q])
        d, _, _ = probe.clearance.distances(ends)
        spacecraft = float(d[:, probe.clearance.category == 0].min())
        variants = {
            "non-binding": ["limits.clearance.spacecraft=0.01", "limits.clearance.self=0.005"],
            "binding": [
                f"limits.clearance.spacecraft={0.9 * spacecraft:.4f}",
                "limits.clearance.self=0.005",
            ],
        }
        problems = {
            name: load_problem(path, [parse_override(s) for s in sets])
            for name, sets in variants.items()
        }
        cost_plain = _screen_cost(plain)
        cost_clear = _screen_cost(problems["non-binding"])
        print(
            f"{task}: screen per trajectory {1e3 * cost_plain:.3f} ms without, "
            f"{1e3 * cost_clear:.3f} ms with clearance ({cost_clear / cost_plain:.2f}x)"
        )
        for seed in range(1, args.seeds + 1):
            base_time, _, base_ok = _solve(plain, seed)
            line = [f"  seed {seed}: none {base_time:.1f} s ({'ok' if base_ok else 'infeasible'})"]
            for name, problem in problems.items():
                seconds, x, ok = _solve(problem, seed)
                scan = _scan_margin(problem, x)
                meshes = [
                    (pair.category, pair.mesh_distance, pair.required)
                    for pair in clearance_pairs(problem, x)
                ]
                mesh_ok = all(m is None or m >= r for _, m, r in meshes)
                line.append(
                    f"{name} {seconds:.1f} s ({seconds / base_time:.2f}x, "
                    f"{'feasible' if ok else 'infeasible'}, 1 ms scan margin {scan:.2e} m, "
                    f"meshes {'clear' if mesh_ok else 'NOT clear'})"
                )
            print("; ".join(line), flush=True)


if __name__ == "__main__":
    main()
