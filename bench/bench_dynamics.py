"""Batched free-floating dynamics against a bare per-sample Pinocchio loop.

Run: ``.venv/bin/python -m bench.bench_dynamics``. Workload: 100 trajectories x the samples of
a 3-segment, 50-samples-per-segment trajectory (150 samples, knots repeated), for the planar
2-DOF robot and a UR5 on a 500 kg spacecraft. "batched" is ``free_floating_dynamics`` (torques,
base twist, base wrench) on the whole (100, 150, n) array with a ``DynamicsWorkspace`` kept
across calls (as a planner keeps one per problem); "fresh" is the same without a workspace (new
work arrays every call); "bare" is only ``pin.crba`` + ``pin.nonLinearEffects`` per sample (no
solve, no wrench), a lower bound of any loop. Each is timed 7 times in the same run,
alternating, on the same samples. CPU time
(``time.process_time``) is the figure of merit, since the machine is shared and wall time is
noisy; the wall-time ratio is printed for reference. ``--save FILE.json`` stores every
run's times (`bench.store`), ``--load FILE.json`` prints the table of a stored run.
"""

from __future__ import annotations

import statistics
import sys
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from bench import store
from bench.timing import interleaved_times
from jerkplan.robot.batch import DynamicsWorkspace, free_floating_dynamics
from jerkplan.robot.configuration import pin_configuration
from jerkplan.robot.examples import example_urdf
from jerkplan.robot.loading import load_urdf
from jerkplan.robot.model import Robot
from jerkplan.robot.spec import SpacecraftSpec

POPULATION = 100
SEGMENTS = 3
PER_SEGMENT = 50
REPEATS = 7


def _states(robot: Robot, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random smooth joint states of shape (POPULATION, SEGMENTS * PER_SEGMENT, n)."""
    n = robot.n_joints
    t = np.concatenate([np.linspace(i, i + 1, PER_SEGMENT) for i in range(SEGMENTS)])
    c = rng.normal(size=(POPULATION, 4, n))
    q = c[:, 0, None] + c[:, 1, None] * t[:, None] + c[:, 2, None] * np.sin(t[:, None])
    qd = c[:, 1, None] + c[:, 2, None] * np.cos(t[:, None])
    qdd = -c[:, 2, None] * np.sin(t[:, None]) + 0 * q
    return q, qd, qdd


def _bare_loop(robot: Robot, q: np.ndarray, qd: np.ndarray) -> Callable[[], None]:
    model = robot.model
    data = model.createData()
    Q = [pin_configuration(robot, x) for x in q.reshape(-1, robot.n_joints)]
    nb = robot.n_base
    V = [np.concatenate([np.zeros(nb), v]) for v in qd.reshape(-1, robot.n_joints)]

    def run() -> None:
        for x, v in zip(Q, V, strict=True):
            pin.crba(model, data, x)
            pin.nonLinearEffects(model, data, x, v)

    return run


NAME = "bench.bench_dynamics"
"""The module, as stored files name their bench."""
CONTENDERS = ("batched", "bare", "fresh")
ROBOTS = ("planar2dof", "ur5")
"""The robots, in the order of the table."""


def measure() -> dict[str, Any]:
    """Per robot and contender, the CPU and wall seconds of every one of the REPEATS runs."""
    rng = np.random.default_rng(1)
    root = Path(__file__).resolve().parents[1]
    sc = SpacecraftSpec(500.0, np.diag([400.0, 400.0, 300.0]), np.array([0.0, 0.0, -1.0]))
    cases = [
        ("planar2dof", load_urdf(root / "robots" / "planar2dof.urdf")),
        ("ur5", load_urdf(example_urdf("ur5") or Path("?"), spacecraft=sc)),
    ]
    robots: dict[str, Any] = {}
    for name, robot in cases:
        q, qd, qdd = _states(robot, rng)
        ws = DynamicsWorkspace()
        times = interleaved_times(
            [
                partial(free_floating_dynamics, robot, q, qd, qdd, workspace=ws),
                _bare_loop(robot, q, qd),
                partial(free_floating_dynamics, robot, q, qd, qdd),
            ],
            REPEATS,
        )
        robots[name] = {
            contender: {"cpu_s": cpu, "wall_s": wall}
            for contender, (cpu, wall) in zip(CONTENDERS, times, strict=True)
        }
    return {
        "population": POPULATION,
        "samples": SEGMENTS * PER_SEGMENT,
        "repeats": REPEATS,
        "robots": robots,
    }


def report(data: dict[str, Any]) -> str:
    """CPU-time medians (ms) of each contender and their ratios to the bare loop's."""

    def ms(robot: str, contender: str, kind: str = "cpu_s") -> float:
        return 1e3 * float(statistics.median(data["robots"][robot][contender][kind]))

    lines = [
        f"{data['population']} trajectories x {data['samples']} samples, CPU-time medians of "
        f"{data['repeats']} alternated runs (wall-time ratio for reference).",
        "",
        "| robot | batched | bare Pinocchio loop | batched / bare | wall batched / bare "
        "| fresh arrays | fresh / bare |",
        "|---|---|---|---|---|---|---|",
    ]
    for robot in [name for name in ROBOTS if name in data["robots"]]:
        batched, bare, fresh = (ms(robot, c) for c in CONTENDERS)
        wall = ms(robot, "batched", "wall_s") / ms(robot, "bare", "wall_s")
        lines.append(
            f"| {robot} | {batched:.2f} ms | {bare:.2f} ms | **{batched / bare:.3f}** | "
            f"{wall:.3f} | {fresh:.2f} ms | {fresh / bare:.3f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run (or ``--load``) and print the table; ``--save`` stores the run."""
    return store.run_without_options(NAME, __doc__, measure, report, argv)


if __name__ == "__main__":
    sys.exit(main())
