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
noisy; the wall-time medians are printed for reference.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
import pinocchio as pin

from bench.timing import interleaved_medians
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


def main() -> None:
    rng = np.random.default_rng(1)
    root = Path(__file__).resolve().parents[1]
    sc = SpacecraftSpec(500.0, np.diag([400.0, 400.0, 300.0]), np.array([0.0, 0.0, -1.0]))
    cases = [
        ("planar2dof", load_urdf(root / "robots" / "planar2dof.urdf")),
        ("ur5", load_urdf(example_urdf("ur5") or Path("?"), spacecraft=sc)),
    ]
    print(f"{POPULATION} trajectories x {SEGMENTS * PER_SEGMENT} samples, median of {REPEATS}")
    print(
        f"{'robot':<12}{'batched cpu ms':>16}{'bare cpu ms':>13}{'ratio':>8}"
        f"{'batched wall ms':>17}{'bare wall ms':>14}{'ratio':>8}"
        f"{'fresh cpu ms':>14}{'ratio':>8}"
    )
    for name, robot in cases:
        q, qd, qdd = _states(robot, rng)
        ws = DynamicsWorkspace()
        (bc, bw), (pc, pw), (fc, _) = interleaved_medians(
            [
                partial(free_floating_dynamics, robot, q, qd, qdd, workspace=ws),
                _bare_loop(robot, q, qd),
                partial(free_floating_dynamics, robot, q, qd, qdd),
            ],
            REPEATS,
        )
        print(
            f"{name:<12}{bc * 1e3:>16.2f}{pc * 1e3:>13.2f}{bc / pc:>8.3f}"
            f"{bw * 1e3:>17.2f}{pw * 1e3:>14.2f}{bw / pw:>8.3f}"
            f"{fc * 1e3:>14.2f}{fc / pc:>8.3f}"
        )


if __name__ == "__main__":
    main()
