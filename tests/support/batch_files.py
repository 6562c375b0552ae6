"""Sweep files for the batch tests: the paper's task on the planar robot, tiny GA, few samples."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

from jerkplan.batch.manifest import TIMING_AND_HOST_FIELDS
from tests.support.problem_files import paper_task

# Kinematic limits plus a torque limit that binds: the LP optimum is not feasible, so the
# GA runs (seeds matter) and tau decides feasibility.
BASE = (
    paper_task(
        '  q: {lower: "-2*pi", upper: "2*pi"}\n  v: 1.2\n  a: 1.0\n  tau: 3.0\n',
        ga="  population: 10\n  generations: 4\n",
    ).replace("  durations: [2, 2, 2]\n", "  durations: 6\n")
    + "sampling: {per_segment: 8}\n"
)


def write_sweep(folder: Path, body: str, base: str = BASE) -> Path:
    """``folder``/base.yaml and ``folder``/sweep.yaml (``problem: base.yaml`` + ``body``)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "base.yaml").write_text(base)
    sweep = folder / "sweep.yaml"
    sweep.write_text("problem: base.yaml\n" + body)
    return sweep


FOUR_RUNS = (
    "grid:\n  task.knots: 1..2\n  ga.seed: [1, 2]\nsolve: {force_search: true, polish: true}\n"
)


def runs_table(folder: Path) -> list[dict[str, str]]:
    """runs.csv without its timing and host columns."""
    rows = list(csv.DictReader(io.StringIO((folder / "runs.csv").read_text())))
    for row in rows:
        for column in TIMING_AND_HOST_FIELDS["runs.csv"]:
            del row[column]
    return rows


def sweep_json(folder: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads((folder / "sweep.json").read_text())
    for key in TIMING_AND_HOST_FIELDS["sweep.json"]:
        del data[key]
    return data


def run_files(folder: Path) -> dict[str, Any]:
    """Every run folder's files, timing and host fields removed: CSV bytes, parsed JSON."""
    files: dict[str, Any] = {}
    for run in sorted(p for p in folder.iterdir() if p.is_dir()):
        for path in sorted(run.iterdir()):
            key = f"{run.name}/{path.name}"
            if path.suffix == ".csv":
                files[key] = path.read_bytes()
                continue
            data = json.loads(path.read_text())
            for field in TIMING_AND_HOST_FIELDS.get(path.name, ()):
                del data[field]
            files[key] = data
    return files


def same_sweep(a: Path, b: Path) -> bool:
    """Two sweep folders hold the same sweep, timing and host fields aside."""
    assert runs_table(a) == runs_table(b)
    assert sweep_json(a) == sweep_json(b)
    assert run_files(a) == run_files(b)
    return True


def synthetic_manifest(path: Path, runs: int, seed: int = 0) -> Path:
    """A runs.csv of ``runs`` rows over three axes (a number, a seed, a text), statuses and
    numbers drawn at random: what a large sweep writes, for the figure's scale tests."""
    import random

    from jerkplan.batch.manifest import runs_csv_bytes

    draw = random.Random(seed)
    axes = ("task.knots", "ga.seed", "robot.example")
    statuses = ("feasible", "feasible", "feasible", "infeasible", "failed")
    rows = []
    for index in range(runs):
        knots, run_seed, robot = 1 + index % 5, index // 5 % 100, ("ur5", "panda")[index % 2]
        status = draw.choice(statuses)
        done = status != "failed"
        rows.append(
            {
                "index": str(index),
                "run": f"knots={knots}_seed={run_seed}_example={robot}_{index}",
                "task.knots": str(knots),
                "ga.seed": str(run_seed),
                "robot.example": robot,
                "seed": str(run_seed),
                "status": status,
                "exit_code": {"feasible": "0", "infeasible": "3"}.get(status, "1"),
                "objective": repr(draw.uniform(1, 5)) if done else "",
                "gap": repr(draw.uniform(0, 0.3)) if done else "",
                "wall_time_s": repr(draw.uniform(0.5, 3)),
                "problem_hash": "0" * 64,
            }
        )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(runs_csv_bytes(axes, rows))
    return path
