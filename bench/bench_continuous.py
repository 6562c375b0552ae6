"""Limits between the samples: worst overshoot under dense re-evaluation, and what it costs.

Run: ``python -m bench.bench_continuous [--repeats N] [--tasks NAME ...] [--save FILE.json]``;
``--load FILE.json`` prints the table of a stored run (`bench.store`).

For every bench task (the kinematic tasks of `bench.quality_tasks`, the configs with torque
and base limits and the light-spacecraft UR5 task), ``solve_problem`` with the task's own
settings twice over, in the same process, with the same code and seed:

- **continuous**: as shipped, every limit held at every instant (docs/method.md section 5);
- **grid**: inside `sample_grid_only`, every limit held at the grid samples only (what
  jerkplan did before #12: the GA, the LP, the restoration, the polish and the judgement all
  by the `jerkplan.limits.Grid` rule, whatever rule each step asks for; this benchmark's
  switch, which patches `LimitSet` in this process: jerkplan itself has no such mode).

Each solution is then re-evaluated densely, independently of jerkplan's limit code: q, v,
a, jerk, torque, base force and moment at `DENSE` points per segment (`KnotSpline.samples`
on a finer grid and `free_floating_dynamics`), the base attitude by the grid's fourth-order
integration on that fine grid. The overshoot of a limit is its largest ``(value - bound) /
scale`` over the dense points (the normalised excess of docs/method.md section 5; <= 1e-9
is met), negative when the limit is met with margin.

Run time: CPU time (``time.process_time``: the machine is shared, wall time measures the
neighbours) of each task run as ``jerkplan solve FILE -o result.csv`` runs it in-process and
as a sweep's worker runs it per run: load the problem file, solve, write the trajectory CSV
and result.json (no figures, which sweeps do not draw). The two rules alternate
``--repeats`` times after one warm-up run of each; medians. Two costs of the continuous-time
rule, ``(t_continuous - t_grid) / t_continuous``:

- **run**: over the whole run (load + solve + write), the share of what a user of ``jerkplan
  solve`` or of a sweep waits for that holding the limits between the samples costs (the
  issue's budget: at most 20 % of solve's time);
- **solve**: over ``solve_problem`` alone, the stricter figure; on the LP-only kinematic
  tasks a solve takes a few milliseconds, so there a fixed few milliseconds of cut rounds
  read as a large share of it.

Solves are deterministic, so repeats differ in timing only.
"""

from __future__ import annotations

import os

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from collections.abc import Iterator  # noqa: E402
from contextlib import contextmanager, nullcontext  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402
from unittest import mock  # noqa: E402

import numpy as np  # noqa: E402

from bench import store  # noqa: E402
from jerkplan.api import Solution, solve  # noqa: E402
from jerkplan.limits import Grid, LimitSet, Rule  # noqa: E402
from jerkplan.problem.loader import load_problem  # noqa: E402
from jerkplan.problem.model import FloatArray, Problem  # noqa: E402
from jerkplan.robot.attitude import attitude_angles  # noqa: E402
from jerkplan.robot.batch import free_floating_dynamics  # noqa: E402
from jerkplan.trajectory.objectives import objective_values  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
TASKS: tuple[tuple[str, Path], ...] = (
    ("paper-kinematic", ROOT / "bench" / "tasks" / "paper-kinematic.yaml"),
    ("three-knots", ROOT / "bench" / "tasks" / "three-knots-unequal.yaml"),
    ("binding-va", ROOT / "bench" / "tasks" / "binding-va.yaml"),
    ("peak", ROOT / "bench" / "tasks" / "peak-objective.yaml"),
    ("ur5-1knot", ROOT / "bench" / "tasks" / "ur5-1knot.yaml"),
    ("ur5-2knots", ROOT / "bench" / "tasks" / "ur5-2knots.yaml"),
    ("planar2dof", ROOT / "configs" / "planar2dof.yaml"),
    ("ur5-spacecraft", ROOT / "configs" / "ur5-spacecraft.yaml"),
    ("ur5-light", ROOT / "bench" / "tasks" / "ur5-light.yaml"),
)
KINDS = ("q", "v", "a", "jerk", "tau", "base_force", "base_moment", "base_attitude")
DENSE = 4000
BUDGET = 0.20
"""The issue's budget for the continuous-time rule: at most 20 % of a run's time."""
"""Dense points per segment (spacing 5e-4 s on 2 s segments)."""


def _joint_overshoot(values: FloatArray, lower: FloatArray, upper: FloatArray) -> float | None:
    """Largest normalised excess of per-joint values (N, n) over finite bounds, or None."""
    half = (upper - lower) / 2.0
    side = np.where(np.isfinite(upper), np.abs(upper), np.abs(lower))
    scale = np.maximum(np.where(np.isfinite(half), half, side), 1e-12)
    parts = []
    if np.isfinite(upper).any():
        keep = np.isfinite(upper)
        parts.append(((values[:, keep] - upper[keep]) / scale[keep]).max())
    if np.isfinite(lower).any():
        keep = np.isfinite(lower)
        parts.append(((lower[keep] - values[:, keep]) / scale[keep]).max())
    return float(max(parts)) if parts else None


def dense_overshoot(problem: Problem, x: FloatArray) -> dict[str, float | None]:
    """Per limit kind, the largest normalised excess over DENSE points per segment."""
    spline = replace(problem.spline, samples_per_segment=DENSE)
    samples = spline.samples(np.asarray(x)[None, :])[0]  # (4, S, N, n)
    n = samples.shape[-1]
    limits = problem.limits
    out: dict[str, float | None] = {}
    jerk = getattr(limits, "jerk", None)
    for order, kind in enumerate(("q", "v", "a", "jerk")):
        bounds = jerk if kind == "jerk" else getattr(limits, kind)
        if bounds is None or not bounds.is_set:
            out[kind] = None
            continue
        values = samples[order].reshape(-1, n)
        out[kind] = _joint_overshoot(values, bounds.lower, bounds.upper)
    dynamics = free_floating_dynamics(problem.robot, samples[0], samples[1], samples[2])
    out["tau"] = (
        _joint_overshoot(dynamics.tau.reshape(-1, n), limits.tau.lower, limits.tau.upper)
        if limits.tau.is_set
        else None
    )
    norms = {
        "base_force": np.linalg.norm(dynamics.base_force, axis=-1).ravel(),
        "base_moment": np.linalg.norm(dynamics.base_moment, axis=-1).ravel(),
    }
    for kind, values in norms.items():
        bound = getattr(limits, kind)
        out[kind] = float((values.max() - bound) / bound) if np.isfinite(bound) else None
    if np.isfinite(limits.base_attitude):
        times = spline.sample_times.ravel()
        twist = dynamics.base_twist.reshape(-1, 6)
        accel = dynamics.base_accel.reshape(-1, 6)
        angle = attitude_angles(times, twist[:, 3:], accel[:, 3:])
        out["base_attitude"] = float((angle.max() - limits.base_attitude) / limits.base_attitude)
    else:
        out["base_attitude"] = None
    return out


RULES = ("grid", "continuous")


@contextmanager
def sample_grid_only() -> Iterator[None]:
    """Every `LimitSet` built inside judges by the `Grid` rule, whatever rule it is given."""
    build = LimitSet.__init__

    def grid(self: LimitSet, problem: Problem, rule: Rule, **needs: bool) -> None:
        build(self, problem, Grid(), **needs)

    with mock.patch.object(LimitSet, "__init__", grid):
        yield


PHASES = ("load", "solve", "write")


def _run(path: Path, rule: str) -> tuple[dict[str, float], Solution]:
    """One run of the task file under ``rule``: CPU seconds per phase and the solution."""
    seconds: dict[str, float] = {}
    with sample_grid_only() if rule == "grid" else nullcontext():
        start = time.process_time()
        problem = load_problem(path)
        loaded = time.process_time()
        solution = solve(problem)
        solved = time.process_time()
        with tempfile.TemporaryDirectory() as folder:
            solution.write(Path(folder) / "result.csv")
        seconds = {"load": loaded - start, "solve": solved - loaded}
        seconds["write"] = time.process_time() - solved
    return seconds, solution


def measure(repeats: int, names: tuple[str, ...] | None = None) -> dict[str, Any]:
    """Per task and rule: median CPU time of each phase and of the run over ``repeats``, the
    dense overshoot of the solution and its objective."""
    results: dict[str, Any] = {}
    for name, path in TASKS:
        if names and name not in names:
            continue
        problem = load_problem(path)
        seconds: dict[str, list[dict[str, float]]] = {rule: [] for rule in RULES}
        solutions: dict[str, Solution] = {}
        for rule in RULES:  # warm-up: first HiGHS call, lazy imports, caches
            _run(path, rule)
        for _ in range(repeats):
            for rule in RULES:
                phases, solutions[rule] = _run(path, rule)
                seconds[rule].append(phases)
        results[name] = {}
        for rule in RULES:
            outcome = solutions[rule].outcome
            assert outcome is not None
            x = np.asarray(outcome.x)
            runs = seconds[rule]
            results[name][rule] = {
                "cpu_s": statistics.median(run["solve"] for run in runs),
                "run_cpu_s": statistics.median(sum(run.values()) for run in runs),
                "cpu_all": runs,
                "objective": _objective(problem, x),
                "source": outcome.source,
                "stop": outcome.stop_reason,
                "evaluations": outcome.evaluations,
                "x": x.tolist(),
                "overshoot": dense_overshoot(problem, x),
            }
    return results


def _objective(problem: Problem, x: FloatArray) -> float:
    return float(objective_values(problem.spline, np.asarray(x)[None, :], problem.objective)[0])


def _cell(value: float | None) -> str:
    if value is None:
        return "-"
    return f"{value:+.1e}"


def _pair(grid: float | None, cont: float | None) -> str:
    """One overshoot cell: ``grid / cont``; ``margin`` when both are well inside (< -0.5),
    ``-`` when the task has no such limit; an overshoot above 1e-9 in bold."""
    if grid is None and cont is None:
        return "-"
    if grid is not None and cont is not None and max(grid, cont) < -0.5:
        return "margin"
    cells = [f"**{_cell(v)}**" if v is not None and v > 1e-9 else _cell(v) for v in (grid, cont)]
    return " / ".join(cells)


def table(results: dict[str, Any]) -> str:
    """Per task: objective, every limit's overshoot and the CPU time, grid / continuous, with
    the continuous-time rule's cost ``(t_cont - t_grid) / t_cont`` (a markdown table)."""
    kinds = [
        kind
        for kind in KINDS
        if any(
            results[name][rule]["overshoot"].get(kind) is not None
            for name in results
            for rule in RULES
        )
    ]
    header = "| task | objective grid / cont | " + " | ".join(kinds)
    header += " | evaluations grid / cont | solve CPU s grid / cont | cost | run CPU s grid / cont"
    lines = [header + " | cost |", "|---" * (len(kinds) + 7) + "|"]
    for name, _ in TASKS:
        if name not in results:
            continue
        grid, cont = results[name]["grid"], results[name]["continuous"]
        if f"{grid['objective']:.7f}" == f"{cont['objective']:.7f}":
            objective = f"{grid['objective']:.7f} (both)"
        else:
            objective = f"{grid['objective']:.7f} / {cont['objective']:.7f}"
        cells = [_pair(grid["overshoot"].get(k), cont["overshoot"].get(k)) for k in kinds]
        evaluations = f"{grid['evaluations']:,} / {cont['evaluations']:,}"
        cpu = f"{grid['cpu_s']:.3g} / {cont['cpu_s']:.3g}"
        cost = (cont["cpu_s"] - grid["cpu_s"]) / cont["cpu_s"]
        run = f"{grid['run_cpu_s']:.3g} / {cont['run_cpu_s']:.3g}"
        run_cost = (cont["run_cpu_s"] - grid["run_cpu_s"]) / cont["run_cpu_s"]
        lines.append(
            f"| {name} | {objective} | {' | '.join(cells)} | {evaluations} | {cpu} | "
            f"{cost:+.0%} | {run} | **{run_cost:+.0%}** |"
        )
    over = [
        name
        for name in results
        if any(
            v is not None and v > 1e-9 for v in results[name]["continuous"]["overshoot"].values()
        )
    ]
    costs = {
        name: (r["continuous"]["run_cpu_s"] - r["grid"]["run_cpu_s"]) / r["continuous"]["run_cpu_s"]
        for name, r in results.items()
    }
    worst = max(costs, key=lambda name: costs[name])
    lines.append("")
    lines.append(
        "Under the continuous-time rule, "
        + (f"a limit is over at a dense point on {', '.join(over)}" if over else "no limit")
        + (" is over at any dense point" if not over else "")
        + f"; its largest cost over the whole run is {costs[worst]:+.0%} "
        f"({worst}), against a budget of {BUDGET:.0%}."
    )
    lines.append("")
    lines.append(
        f"Overshoot: the largest (value - bound) / scale at {DENSE} points per segment (<= 1e-9 "
        "is met, negative is margin, margin: below -0.5 under both rules, -: no such limit); "
        "solve CPU s: median CPU time of the solve; run CPU s: of the whole run (load the "
        "file, solve, write the CSV and result.json); cost = (t_cont - t_grid) / t_cont."
    )
    return "\n".join(lines)


NAME = "bench.bench_continuous"
"""The module, as stored files name their bench."""


def report(data: dict[str, Any]) -> str:
    """The report of a run stored as ``{"repeats": N, "tasks": measure(...)}``."""
    return f"CPU-time medians of {data['repeats']} runs per rule, alternated.\n\n" + table(
        data["tasks"]
    )


def main(argv: list[str] | None = None) -> int:
    """Run (or ``--load``) and print the table; ``--save`` stores the run."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--tasks", nargs="*", default=None, help="task names (default: all)")
    store.add_arguments(parser)
    given = store.arguments(argv)
    args = parser.parse_args(given)
    if args.load is not None:
        print(report(store.load(args.load, NAME)["data"]))
        return 0
    names = tuple(args.tasks) if args.tasks else None
    unknown = set(names or ()) - {name for name, _ in TASKS}
    if unknown:
        parser.error(f"unknown task(s) {sorted(unknown)}; known: {[n for n, _ in TASKS]}")
    metadata = store.run_metadata(NAME, given)
    results = measure(args.repeats, names)
    data = {"repeats": args.repeats, "tasks": results}
    if args.save is not None:
        store.save(args.save, NAME, metadata, data)
    print(report(data))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
