"""Limits between the samples: worst overshoot under dense re-evaluation, and what it costs.

Run: ``python -m bench.bench_continuous [--repeats N] [--tasks NAME ...]``.

For every bench task (the kinematic tasks of `bench.quality_tasks`, the configs with torque
and base limits and the light-spacecraft UR5 task), ``solve_problem`` with the task's own
settings twice over, in the same process, with the same code and seed:

- **continuous**: as shipped, every limit held at every instant (docs/method.md section 5);
- **grid**: inside `jerkplan.limits.limit_set.sample_grid_only`, every limit held at the grid
  samples only (what jerkplan did before #12: the GA, the LP, the restoration, the polish
  and the judgement all at ``grid`` resolution; a benchmark's switch, not a CLI setting).

Each solution is then re-evaluated densely, independently of jerkplan's limit code: q, v,
a, jerk, torque, base force and moment at `DENSE` points per segment (`KnotSpline.samples`
on a finer grid and `free_floating_dynamics`), the base attitude by the grid's fourth-order
integration on that fine grid. The overshoot of a limit is its largest ``(value - bound) /
scale`` over the dense points (the normalised excess of docs/method.md section 5; <= 1e-9
is met), negative when the limit is met with margin.

Run time: CPU time of each solve (``time.process_time``: the machine is shared, wall time
measures the neighbours), the two rules alternated ``--repeats`` times after one warm-up
solve of each, medians. The cost of the continuous-time rule is ``(t_continuous - t_grid) /
t_continuous``, the share of the shipped solve's time that holding the limits between the
samples costs (the issue's budget: at most 20 %). Solves are deterministic, so repeats differ
in timing only.
"""

from __future__ import annotations

import os

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from jerkplan.limits.limit_set import sample_grid_only  # noqa: E402
from jerkplan.planning.solve import SolveOptions, solve_problem  # noqa: E402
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


def _solve(problem: Problem, rule: str) -> tuple[float, Any]:
    """One solve under ``rule``: (CPU seconds, outcome)."""
    start = time.process_time()
    if rule == "grid":
        with sample_grid_only():
            outcome = solve_problem(problem, SolveOptions())
    else:
        outcome = solve_problem(problem, SolveOptions())
    return time.process_time() - start, outcome


def measure(repeats: int, names: tuple[str, ...] | None = None) -> dict[str, Any]:
    """Per task and rule: median solve CPU time over ``repeats`` and the dense overshoot."""
    results: dict[str, Any] = {}
    for name, path in TASKS:
        if names and name not in names:
            continue
        problem = load_problem(path)
        seconds: dict[str, list[float]] = {rule: [] for rule in RULES}
        outcomes: dict[str, Any] = {}
        for rule in RULES:  # warm-up: first HiGHS call, lazy imports, caches
            _solve(problem, rule)
        for _ in range(repeats):
            for rule in RULES:
                cpu, outcomes[rule] = _solve(problem, rule)
                seconds[rule].append(cpu)
        results[name] = {}
        for rule in RULES:
            outcome = outcomes[rule]
            x = np.asarray(outcome.x)
            results[name][rule] = {
                "cpu_s": statistics.median(seconds[rule]),
                "cpu_all": seconds[rule],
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


def table(results: dict[str, Any]) -> str:
    """Per task: objective, every limit's overshoot and the CPU time, grid / continuous."""
    lines = []
    header = f"{'task':<15}{'objective grid/cont':>22} " + " ".join(f"{k:>17}" for k in KINDS)
    header += f" {'evals grid/cont':>16} {'CPU s grid/cont':>16} {'cost':>6}"
    lines.append(header)
    for name, _ in TASKS:
        if name not in results:
            continue
        grid, cont = results[name]["grid"], results[name]["continuous"]
        objective = f"{grid['objective']:.7f}/{cont['objective']:.7f}"
        cells = [
            f"{_cell(grid['overshoot'].get(kind))}/{_cell(cont['overshoot'].get(kind))}".rjust(17)
            for kind in KINDS
        ]
        evaluations = f"{grid['evaluations']}/{cont['evaluations']}"
        cpu = f"{grid['cpu_s']:.3f}/{cont['cpu_s']:.3f}"
        cost = (cont["cpu_s"] - grid["cpu_s"]) / cont["cpu_s"]
        lines.append(
            f"{name:<15}{objective:>22} {' '.join(cells)} {evaluations:>16} {cpu:>16} {cost:>+6.0%}"
        )
    lines.append(
        "  cells: grid/continuous rule; overshoot = largest (value - bound) / scale at "
        f"{DENSE} points per segment (<= 1e-9 is met, negative = margin, - = no limit); "
        "evals: trajectories evaluated; CPU s: median solve CPU time; "
        "cost = (t_continuous - t_grid) / t_continuous"
    )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--tasks", nargs="*", default=None, help="task names (default: all)")
    parser.add_argument("--json", type=Path, default=None, help="also write the numbers here")
    args = parser.parse_args(argv)
    names = tuple(args.tasks) if args.tasks else None
    unknown = set(names or ()) - {name for name, _ in TASKS}
    if unknown:
        parser.error(f"unknown task(s) {sorted(unknown)}; known: {[n for n, _ in TASKS]}")
    results = measure(args.repeats, names)
    if args.json is not None:
        args.json.write_text(json.dumps(results))
    print(table(results))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
