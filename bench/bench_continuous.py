"""Limits between the samples: worst overshoot under dense re-evaluation, and what it costs.

Run: ``python -m bench.bench_continuous [--before-path DIR] [--repeats N]``.

For every bench task (the kinematic tasks of `bench.quality_tasks` and the configs with
torque and base limits), ``solve_problem`` with the task's own settings, then the solution
re-evaluated densely, independently of jerkplan's limit code: q, v, a, jerk, torque, base
force and moment at `DENSE` points per segment (`KnotSpline.samples` on a finer grid and
`free_floating_dynamics`), the base attitude by the grid's fourth-order integration on that
fine grid. The overshoot of a limit is its largest ``(value - bound) / scale`` over the dense
points (the normalised excess of docs/method.md section 5; <= 1e-9 is met), negative when
the limit is met with margin. CPU time of the solve (``time.process_time``, the machine is
shared) is the median of ``--repeats`` runs.

``--before-path DIR`` runs the same measurement with the jerkplan of a checkout at ``DIR``
(for example ``git worktree add --detach /tmp/before <commit>``) in a subprocess, before the
current one, and prints both side by side with the time ratio (after / before) of each task.
The script uses only interfaces both have (problem loading, ``solve_problem``, the spline and
the batched dynamics).
"""

from __future__ import annotations

import os

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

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


def measure(repeats: int) -> dict[str, Any]:
    """Solve every task ``repeats`` times (CPU time) and re-evaluate the last solution."""
    results: dict[str, Any] = {}
    for name, path in TASKS:
        problem = load_problem(path)
        seconds = []
        outcome = None
        for _ in range(repeats):
            start = time.process_time()
            outcome = solve_problem(problem, SolveOptions())
            seconds.append(time.process_time() - start)
        assert outcome is not None
        objective = outcome.polished.objective_after if outcome.polished is not None else None
        results[name] = {
            "cpu_s": statistics.median(seconds),
            "objective": float(objective) if objective is not None else None,
            "source": outcome.source,
            "x": np.asarray(outcome.x).tolist(),
            "overshoot": dense_overshoot(problem, np.asarray(outcome.x)),
        }
    return results


def _objective(problem: Problem, x: FloatArray) -> float:
    return float(objective_values(problem.spline, np.asarray(x)[None, :], problem.objective)[0])


def _cell(value: float | None) -> str:
    if value is None:
        return "-"
    return f"{value:+.1e}"


def table(before: dict[str, Any] | None, after: dict[str, Any]) -> str:
    """The overshoot of every limit per task (before / after) and the solve's CPU time."""
    lines = []
    header = f"{'task':<15}{'objective':>24} " + " ".join(f"{k:>17}" for k in KINDS)
    header += f" {'CPU s':>15} {'ratio':>6}"
    lines.append(header)
    for name, path in TASKS:
        problem = load_problem(path)
        new = after[name]
        old = before.get(name) if before else None
        objective = f"{_objective(problem, np.array(new['x'])):.7f}"
        if old is not None:
            objective = f"{_objective(problem, np.array(old['x'])):.7f}/{objective}"
        cells = []
        for kind in KINDS:
            a = new["overshoot"].get(kind)
            b = old["overshoot"].get(kind) if old is not None else None
            cells.append(f"{_cell(b) + '/' if old is not None else ''}{_cell(a)}".rjust(17))
        cpu = f"{new['cpu_s']:.2f}"
        ratio = "-"
        if old is not None:
            cpu = f"{old['cpu_s']:.2f}/{cpu}"
            ratio = f"{new['cpu_s'] / old['cpu_s']:.2f}"
        lines.append(f"{name:<15}{objective:>24} {' '.join(cells)} {cpu:>15} {ratio:>6}")
    lines.append(
        "  cells: before/after normalised overshoot (largest (value - bound) / scale at "
        f"{DENSE} points per segment; <= 1e-9 is met, negative = margin; - = no limit); "
        "CPU s: median solve CPU time, before/after; ratio = after / before"
    )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before-path", type=Path, default=None)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", type=Path, default=None, help="write this run's numbers")
    args = parser.parse_args(argv)
    before = None
    if args.before_path is not None:
        out = Path(os.environ.get("TMPDIR", "/tmp")) / "bench_continuous_before.json"
        env = {**os.environ, "PYTHONPATH": f"{args.before_path}:{ROOT}"}
        command = [sys.executable, str(Path(__file__).resolve())]
        command += ["--repeats", str(args.repeats), "--json", str(out)]
        subprocess.run(command, env=env, check=True, cwd=args.before_path)
        before = json.loads(out.read_text())
    after = measure(args.repeats)
    if args.json is not None:
        args.json.write_text(json.dumps(after))
        return 0
    print(table(before, after))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
