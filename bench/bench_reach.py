"""End-effector goals on reachable targets: ``python -m bench.bench_reach``.

For each robot (a UR5 and a Panda with the spacecraft, limits and search box of
configs/ur5-spacecraft.yaml and configs/panda-spacecraft.yaml; the planar robot of
configs/planar2dof.yaml with ``--robots planar``), ``--count`` seeded targets (50 by
default), each reachable by construction: a joint goal drawn uniformly in the search box,
the kinematic LP's optimum to it (or, when that breaks a dynamic limit, the baseline
straight path) kept only if it meets every limit, and its end pose in the inertial frame
(position and roll-pitch-yaw) made the target. Each target is solved with jerkplan's
defaults (`jerkplan.api.solve`); success is a feasible result: every limit held at every
instant and the pose within its tolerance (1e-4 m, 1e-3 rad). Printed per robot: successes,
median and largest solve time, and the median ratio of the solved jerk objective to the
known motion's.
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
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

from bench import store  # noqa: E402
from jerkplan import api  # noqa: E402
from jerkplan.bound.lp import kinematic_bound  # noqa: E402
from jerkplan.errors import InputError  # noqa: E402
from jerkplan.limits import LimitSet, MotionSampler, Report  # noqa: E402
from jerkplan.problem.model import FloatArray, Problem  # noqa: E402
from jerkplan.robot.end_pose import end_pose  # noqa: E402
from jerkplan.trajectory.baseline import baseline_knots  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = {
    "ur5": ROOT / "configs" / "ur5-spacecraft.yaml",
    "panda": ROOT / "configs" / "panda-spacecraft.yaml",
    "planar": ROOT / "configs" / "planar2dof.yaml",
}
DRAWS = 200
"""Joint goals drawn at most per target before giving up on a feasible known motion."""


@dataclass(frozen=True)
class Target:
    """A reachable target: its YAML goal line and the known motion's objective."""

    goal: str
    known: float


def _with_goal(text: str, goal: str, folder: Path, name: str) -> Path:
    """The config ``text`` with its one-line ``goal:`` replaced by ``goal``, written out."""
    lines = [
        f"  goal: {goal}" if line.startswith("  goal:") else line for line in text.splitlines()
    ]
    path = folder / name
    urdf = f"urdf: {ROOT / 'robots'}/"  # the file moves: its URDF path may not be relative
    path.write_text("\n".join(lines).replace("urdf: ../robots/", urdf) + "\n")
    return path


def _feasible_motion(problem: Problem) -> FloatArray | None:
    """The kinematic LP's optimum, else the baseline, if it meets every limit; else None."""
    report = LimitSet(problem, Report())
    candidates = []
    bound = kinematic_bound(problem)
    if bound.x is not None:
        candidates.append(bound.x)
    candidates.append(
        np.clip(baseline_knots(problem.spline), problem.search_lower, problem.search_upper)
    )
    for x in candidates:
        if report.feasible(report.motion(x[None]))[0]:
            return x
    return None


def _target(name: str, text: str, folder: Path, rng: np.random.Generator) -> Target:
    """A target reached by a random feasible joint motion of config ``text``."""
    base = api.load_problem(CONFIGS[name])
    lo, hi = base.search_q.lower, base.search_q.upper
    planar = name == "planar"
    for _ in range(DRAWS):
        q = rng.uniform(lo, hi)
        values = ", ".join(f"{v:.6f}" for v in q)
        try:
            problem = api.load_problem(_with_goal(text, f"{{q: [{values}]}}", folder, "joint.yaml"))
        except InputError:  # a goal outside the limits: draw again
            continue
        x = _feasible_motion(problem)
        if x is None:
            continue
        # the base rotation at the end, integrated as a goal's judgement integrates it
        motion = MotionSampler(problem, dynamics=True, attitude=True)(x[None])
        assert motion.base_rotation is not None
        rotation = motion.base_rotation[:, -1, -1]
        pose = end_pose(problem.robot, problem.spline.start.q, q[None], rotation)
        p, R = pose.position[0], pose.rotation[0]
        known = float(api.evaluate(problem, x).objective)
        if planar:
            angle = float(np.arctan2(R[1, 0], R[0, 0]))
            goal = (
                f"{{end_effector: {{position: [{p[0]:.9f}, {p[1]:.9f}], "
                f"orientation: {{angle: {angle:.9f}}}}}}}"
            )
        else:
            rpy = pin.rpy.matrixToRpy(R)
            goal = (
                f"{{end_effector: {{position: [{p[0]:.9f}, {p[1]:.9f}, {p[2]:.9f}], "
                f"orientation: {{rpy: [{rpy[0]:.9f}, {rpy[1]:.9f}, {rpy[2]:.9f}]}}}}}}"
            )
        return Target(goal=goal, known=known)
    raise RuntimeError(f"no feasible joint motion in {DRAWS} draws for {name}")


NAME = "bench.bench_reach"


def measure(robots: list[str], count: int, seed: int) -> dict[str, Any]:
    """Per robot, ``count`` seeded reachable targets solved with jerkplan's defaults: one
    row per target (status, wall and CPU seconds, objective, the known motion's objective)."""
    runs: dict[str, list[dict[str, Any]]] = {}
    for name in robots:
        text = CONFIGS[name].read_text()
        rng = np.random.default_rng(seed)
        rows: list[dict[str, Any]] = []
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp)
            for i in range(count):
                target = _target(name, text, folder, rng)
                problem = api.load_problem(_with_goal(text, target.goal, folder, "reach.yaml"))
                started, cpu_started = time.perf_counter(), time.process_time()
                solution = api.solve(problem)
                row = {
                    "target": i,
                    "goal": target.goal,
                    "status": solution.status,
                    "seconds": round(time.perf_counter() - started, 3),
                    "cpu_seconds": round(time.process_time() - cpu_started, 3),
                    "objective": float(solution.objective),
                    "known": target.known,
                }
                rows.append(row)
                print(
                    f"{name} {i:2d}: {row['status']:10s} {row['seconds']:6.1f} s  objective "
                    f"{row['objective']:.4g} (known {target.known:.4g})",
                    file=sys.stderr,
                    flush=True,
                )
        runs[name] = rows
    return {
        "count": count,
        "seed": seed,
        "configs": {n: _config_name(n) for n in robots},
        "runs": runs,
    }


def _config_name(name: str) -> str:
    return str(CONFIGS[name].relative_to(ROOT))


def report(data: dict[str, Any]) -> str:
    """The table: per robot, successes, solve times and the jerk against the known motion's."""
    lines = [
        f"{data['count']} seeded reachable targets per robot (seed {data['seed']}), each solved "
        "by `jerkplan.solve` with the defaults; success: every limit held at every instant and "
        "the end pose within its tolerance (1e-4 m, 1e-3 rad).",
        "",
        "| robot | config | successes | solve wall s, median (max) | CPU s, median "
        "| jerk objective / known motion's, median (max) |",
        "|---|---|---|---|---|---|",
    ]
    for name, rows in data["runs"].items():
        feasible = [row for row in rows if row["status"] == "feasible"]
        ratios = [row["objective"] / row["known"] for row in feasible if row["known"] > 0]
        wall = [row["seconds"] for row in rows]
        cpu = [row["cpu_seconds"] for row in rows]
        ratio = f"{statistics.median(ratios):.3f} ({max(ratios):.3f})" if ratios else "-"
        lines.append(
            f"| {name} | `{data['configs'][name]}` | {len(feasible)}/{len(rows)} | "
            f"{statistics.median(wall):.1f} ({max(wall):.1f}) | {statistics.median(cpu):.1f} | "
            f"{ratio} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run (or ``--load``) and print the report; ``--save`` stores the run."""
    parser = argparse.ArgumentParser(prog="python -m bench.bench_reach", description=__doc__)
    parser.add_argument("--count", type=int, default=50, help="targets per robot")
    parser.add_argument("--robots", nargs="+", default=["ur5", "panda"], choices=sorted(CONFIGS))
    parser.add_argument("--seed", type=int, default=0)
    return store.run(
        parser,
        NAME,
        lambda args: measure(list(args.robots), args.count, args.seed),
        report,
        argv,
    )


if __name__ == "__main__":
    sys.exit(main())
