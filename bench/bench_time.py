"""Time as a decision: the shortest motion against a bisection of ``jerkplan bound``, a free
split against the even one, and the jerk-time front's ends against single-objective runs.

Run: ``python -m bench.bench_time [--tasks NAME ...] [--population P] [--generations G]
[--ur5-population P] [--ur5-generations G] [--points N] [--save FILE.json]``; ``--load
FILE.json`` prints the table of a stored run (`bench.store`); docs/benchmarks.md renders
bench/results/time.json.

For each task (by default the paper's task with its torque and base limits, the same
without them, and the UR5 on a 400 kg spacecraft of configs/ur5-spacecraft.yaml, whose
base-moment limit binds at short totals; the kinematic UR5 task on request), with the total
free in [``min``, ``max``], and the GA's sizes of ``--population`` and ``--generations``
(``--ur5-population`` and ``--ur5-generations`` for the UR5 tasks, default the same):

- **reference**: the smallest total T, split evenly, at which ``jerkplan bound --set
  task.durations=T`` gives knots that meet every limit (the LP optimum judged exactly),
  bisected to 1e-3 (relative) from a total at which the LP is infeasible;
- **even**: ``objective: time`` with ``split: even``; its upper bound (a motion judged
  feasible) and certified kinematic lower bound;
- **free**: the same with ``split: free``;
- **front**: ``objective: [segment-peak-sum, time]`` with ``points`` totals; its jerk end
  against a jerk solve at the largest total, its time end against **even**.

Checks (the issue's): even <= reference x 1.005 and even >= reference x (1 - 1e-3) - where
the LP optimum at the reference meets the dynamic limits the search can do better, so
below is reported, not failed, for tasks with dynamic limits; free <= even; the front has
at least 20 points (``--points``) and its ends match the single-objective runs within 1 %.
"""

from __future__ import annotations

import os

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

from bench import store  # noqa: E402
from jerkplan.api import load_problem, lower_bound, solve  # noqa: E402
from jerkplan.bound.lp import certified  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TOLERANCE = 1e-3


NAME = "bench.bench_time"
"""The module, as stored files name their bench."""


@dataclass(frozen=True)
class Task:
    name: str
    path: Path
    low: float
    high: float
    ur5: bool = False


TASKS = {
    "paper": Task("paper", ROOT / "configs" / "planar2dof.yaml", 3.0, 8.0),
    "paper-kinematic": Task("paper-kinematic", ROOT / "bench/tasks/paper-kinematic.yaml", 3.0, 8.0),
    "ur5-spacecraft": Task(
        "ur5-spacecraft", ROOT / "configs/ur5-spacecraft.yaml", 4.0, 20.0, ur5=True
    ),
    "ur5-1knot": Task("ur5-1knot", ROOT / "bench/tasks/ur5-1knot.yaml", 1.0, 8.0, ur5=True),
}
DEFAULT_TASKS = ("paper", "paper-kinematic", "ur5-spacecraft")


def _ga(population: int, generations: int) -> list[str]:
    return [f"ga.population={population}", f"ga.generations={generations}"]


def reference(task: Task, settings: list[str]) -> tuple[float, float, int]:
    """(infeasible total, feasible total, bounds solved) of the bisection of ``bound``."""
    count = 0

    def feasible(total: float) -> bool | None:
        """True: the LP optimum meets every limit; False: the LP is infeasible; None: the
        LP is feasible but its optimum breaks a dynamic limit."""
        nonlocal count
        count += 1
        problem = load_problem(task.path, [f"task.durations={total!r}", *settings])
        bound = lower_bound(problem)
        if bound.status == "infeasible":
            return False
        return True if certified(problem, bound) else None

    low, high = task.low / 4.0, task.high
    for _ in range(8):  # the LP optimum may never meet a limit of the path (attitude)
        if feasible(high) is True:
            break
        low, high = high, 2.0 * high
    else:
        return low, float("nan"), count
    while feasible(low) is not False and low > 1e-3:
        low /= 2.0
    while high - low > TOLERANCE * high:
        middle = 0.5 * (low + high)
        verdict = feasible(middle)
        if verdict is True:
            high = middle
        else:
            low = middle  # infeasible, or the LP optimum breaks a dynamic limit
    return low, high, count


def _timed(task: Task, split: str, objective: str, settings: list[str], points: int) -> Any:
    durations = (
        f"{{total: {{min: {task.low}, max: {task.high}}}, split: {split}, points: {points}}}"
    )
    problem = load_problem(
        task.path, [f"task.durations={durations}", f"objective={objective}", *settings]
    )
    started = time.process_time()
    solution = solve(problem)
    return solution, time.process_time() - started


def run_task(task: Task, population: int, generations: int, points: int) -> dict[str, Any]:
    """One task's row: the reference, the even and free shortest motions, the front and the
    jerk solve at the largest total, with the CPU seconds of each."""
    settings = _ga(population, generations)
    started = time.process_time()
    ref_low, ref_high, bounds = reference(task, settings)
    reference_cpu = time.process_time() - started
    even, even_cpu = _timed(task, "even", "time", settings, points)
    free, free_cpu = _timed(task, "free", "time", settings, points)
    front, front_cpu = _timed(task, "even", "[segment-peak-sum, time]", settings, points)
    at_max = load_problem(task.path, [f"task.durations={task.high!r}", *settings])
    started = time.process_time()
    jerk_alone = solve(at_max)
    alone_cpu = time.process_time() - started
    even_time, free_time = even.time_info, free.time_info
    assert even_time is not None and free_time is not None and front.front is not None
    assert even_time.total is not None  # the even split's shortest motion was found
    F = front.front.objectives
    dynamic = at_max.limits.needs_dynamics
    even_total = float(even_time.total)
    return {
        "task": task.name,
        "config": str(task.path.relative_to(ROOT)),
        "range": [task.low, task.high],
        "population": population,
        "generations": generations,
        "dynamic": dynamic,
        "reference": ref_high,
        "reference_infeasible": ref_low,
        "reference_bounds": bounds,
        "reference_cpu_s": reference_cpu,
        "even": even_total,
        "even_feasible": even.status == "feasible",
        "even_lower": even_time.lower_bound.value,
        "even_certified_lower": even_time.lower_bound.certified,
        "even_cpu_s": even_cpu,
        "free": free_time.total,
        "free_feasible": free.status == "feasible",
        "free_fractions": free_time.fractions,
        "free_cpu_s": free_cpu,
        "front_points": int(F.shape[0]),
        "front_totals": [float(t) for t in F[:, 1]],
        "front_jerks": [float(j) for j in F[:, 0]],
        "front_jerk_end": float(F[:, 0].min()),
        "jerk_alone_at_max": float(jerk_alone.objective),
        "jerk_alone_cpu_s": alone_cpu,
        "front_time_end": float(F[:, 1].min()),
        "front_cpu_s": front_cpu,
        "even_over_reference": even_total / ref_high - 1.0,
    }


def checks(row: dict[str, Any], points: int) -> dict[str, bool]:
    """The issue's checks of one row (module docstring), by name."""
    over = row["even_over_reference"]
    ok_below = over >= -TOLERANCE or row["dynamic"]
    return {
        "even <= reference + 0.5 %": over <= 0.005,
        "even >= reference - tolerance": ok_below,
        "free <= even": row["free"] <= row["even"] * (1 + 1e-12),
        f"front >= {points} points": row["front_points"] >= min(points, 20),
        "jerk end within 1 %": abs(row["front_jerk_end"] / row["jerk_alone_at_max"] - 1) <= 0.01,
        "time end within 1 %": abs(row["front_time_end"] / row["even"] - 1) <= 0.01,
    }


def failed(data: dict[str, Any]) -> bool:
    """Whether any row of a run fails a check."""
    return any(not all(checks(row, data["points"]).values()) for row in data["rows"])


def table(rows: list[dict[str, Any]], points: int) -> str:
    """The markdown table of ``rows``: totals in s, the checks' verdicts."""
    lines = [
        "| task | GA | reference [s] | even [s] (vs reference) | LP lower [s] | free [s] | "
        "front points | jerk end / alone | time end / even | CPU [s] | checks |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        failures = [name for name, ok in checks(row, points).items() if not ok]
        below = row["even_over_reference"] < -TOLERANCE
        verdict = "all pass" if not failures else "FAIL: " + "; ".join(failures)
        if below and not failures:
            verdict += " (even below the LP optimum's reference: dynamic limits)"
        cpu = sum(row[key] for key in row if key.endswith("_cpu_s"))
        lower = "-" if row["even_lower"] is None else f"{row['even_lower']:.5g}"
        if row["even_certified_lower"]:
            lower += " (certified)"
        lines.append(
            f"| {row['task']} | {row['population']} x {row['generations']} | "
            f"{row['reference']:.5g} | {row['even']:.5g} "
            f"({100 * row['even_over_reference']:+.2f} %) | {lower} | "
            f"{row['free']:.5g} | {row['front_points']} | "
            f"{row['front_jerk_end'] / row['jerk_alone_at_max']:.4f} | "
            f"{row['front_time_end'] / row['even']:.4f} | {cpu:.0f} | {verdict} |"
        )
    return "\n".join(lines)


def report(data: dict[str, Any]) -> str:
    """The stored run's report: the table and what its columns are."""
    return (
        f"Totals in seconds; the reference bisected to {data['tolerance']:g} (relative); the "
        f"front asked for {data['points']} totals; GA population x generations per task; CPU "
        f"seconds of the whole row (reference, three time solves and the jerk solve).\n\n"
        + table(data["rows"], data["points"])
    )


def measure(args: argparse.Namespace) -> dict[str, Any]:
    """Every task of ``args.tasks``, each row printed (stderr) as it is done."""
    wall = time.perf_counter()
    rows = []
    for name in args.tasks:
        task = TASKS[name]
        population = args.ur5_population if task.ur5 else args.population
        generations = args.ur5_generations if task.ur5 else args.generations
        population = args.population if population is None else population
        generations = args.generations if generations is None else generations
        rows.append(run_task(task, population, generations, args.points))
        print(table(rows[-1:], args.points), file=sys.stderr, flush=True)
    return {
        "rows": rows,
        "points": args.points,
        "tolerance": TOLERANCE,
        "wall_s": time.perf_counter() - wall,
    }


def main(argv: list[str] | None = None) -> int:
    """Run (or ``--load``) and print the report; ``--save`` stores the run; exit 1 when a
    check fails."""
    parser = argparse.ArgumentParser(prog=f"python -m {NAME}", description=__doc__)
    parser.add_argument("--tasks", nargs="+", default=list(DEFAULT_TASKS), choices=list(TASKS))
    parser.add_argument("--population", type=int, default=40)
    parser.add_argument("--generations", type=int, default=60)
    parser.add_argument("--ur5-population", type=int, default=None)
    parser.add_argument("--ur5-generations", type=int, default=None)
    parser.add_argument("--points", type=int, default=20)
    seen: list[dict[str, Any]] = []

    def shown(data: dict[str, Any]) -> str:
        seen.append(data)
        return report(data)

    done = store.run(parser, NAME, measure, shown, argv)
    return 1 if done == 0 and seen and failed(seen[0]) else done


if __name__ == "__main__":
    sys.exit(main())
