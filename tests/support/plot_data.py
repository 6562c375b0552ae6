"""Real results for the reader, plot and schema tests, written by the real writer.

The problem is the paper's task on the planar 2-DOF space robot (``configs/planar2dof.yaml``):
``solved`` runs a short GA search (so the result has a GA history, a bound and a polish
block), ``evaluated`` judges the paper's published knots (no search). ``kinematic_only``
derives what the writer never produces: a CSV with only the required columns and no JSON.
"""

from __future__ import annotations

import functools
import time
from pathlib import Path

from jerkplan.output.columns import COLUMN_GROUPS
from jerkplan.output.writer import WrittenResult, write_trajectory
from jerkplan.problem.knots_file import load_knots
from jerkplan.problem.loader import load_problem
from jerkplan.problem.model import Problem

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "configs" / "planar2dof.yaml"
PAPER_KNOTS = ROOT / "configs" / "paper-knots.yaml"
V0 = ROOT / "tests" / "data" / "v0" / "result.csv"
"""A result written before ``schema_version`` existed (jerkplan solve, per_segment 4)."""
JOINTS = ("joint1", "joint2")
DURATIONS = (2.0, 2.0, 2.0)
PER_SEGMENT = 50


@functools.cache
def planar_problem() -> Problem:
    """The paper's task, loaded once per test process."""
    return load_problem(CONFIG)


def solved(folder: Path, stem: str = "result") -> WrittenResult:
    """``jerkplan solve`` in-process with a tiny search; writes ``<stem>.csv`` and ``.json``."""
    from jerkplan.output.result_parts import ga_block, solve_parts
    from jerkplan.planning.solve import SolveOptions, solve_problem

    started = time.perf_counter()
    problem = planar_problem()
    outcome = solve_problem(
        problem, SolveOptions(seed=3, generations=6, population=12, polish=True), None
    )
    return write_trajectory(
        problem,
        outcome.x,
        folder / f"{stem}.csv",
        command="solve",
        started=started,
        interrupted=outcome.interrupted,
        ga=ga_block(outcome),
        lower_bound=outcome.bound.value,
        certified=outcome.certified,
        parts=solve_parts(outcome),
    )


def evaluated(folder: Path, stem: str = "result") -> WrittenResult:
    """``jerkplan evaluate`` of the paper's knots in-process (no GA, infeasible)."""
    problem = planar_problem()
    x = load_knots(PAPER_KNOTS, problem)
    return write_trajectory(
        problem, x, folder / f"{stem}.csv", command="evaluate", started=time.perf_counter()
    )


def kinematic_only(csv_path: Path) -> Path:
    """Keep only the required columns of a written CSV and remove its JSON; returns the CSV."""
    lines = csv_path.read_text().splitlines()
    header = lines[0].split(",")
    keep_names = {
        name for group in COLUMN_GROUPS if group.required for name in group.columns(JOINTS)
    }
    keep = [i for i, name in enumerate(header) if name in keep_names]
    rows = [[row.split(",")[i] for i in keep] for row in lines]
    csv_path.write_text("\n".join(",".join(row) for row in rows) + "\n")
    csv_path.with_suffix(".json").unlink(missing_ok=True)
    return csv_path
